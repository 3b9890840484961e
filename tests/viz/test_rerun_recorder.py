"""The Rerun adapter, read back through the `rerun` CLI that ships with the wheel."""

from pathlib import Path

import numpy as np
import pytest

from nsbench.core.records import GenerationRecord, Rollouts
from tests.helpers import entity_columns, entity_rows


def fake_record(g, m=6, length=5):
    rng = np.random.default_rng(g)
    pop = Rollouts(rng.normal(size=m), rng.normal(size=(m, length * 2)), rng.normal(size=(m, length, 2)),
                   np.full(m, 10), np.zeros((m, 2)), np.zeros((m, 2)), np.ones(m))
    metrics = {"generation": g, "centre_return": 1.0 + g, "pop_return_mean": 0.5, "pop_return_max": 2.0,
               "novelty_mean": 0.3, "novelty_max": 0.9, "w": 0.5, "model_loss": 0.1}
    return GenerationRecord(g, metrics, pop, pop.take(slice(0, 1)), rng.random(m), rng.normal(size=(20, length * 2)))


def test_adapter_logs_expected_entities_per_generation(tmp_path):
    from nsbench.viz.rerun_recorder import RerunRecorder

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="r1", bc_dim=2,
                        behavior_length=5, every=2, max_paths=4)
    for g in range(6):
        rec.on_generation(fake_record(g))
    rec.close()
    rows = entity_rows(tmp_path / "recording.rrd")
    for k in ("centre_return", "pop_return_mean", "pop_return_max"):
        assert rows[f"/metrics/returns/{k}"] == 6
    assert rows["/metrics/pressure/w"] == 6 and rows["/metrics/loss/model_loss"] == 6  # w and the loss apart
    for path in ("/behavior/bc_dim_0/population", "/behavior/bc_dim_0/centre", "/behavior/bc_dim_1/archive"):
        assert rows[path] == 3, path  # every=2: generations 0, 2, 4
    assert not any(p.startswith("/paths") or p.startswith("/bodies/g") for p in rows)  # no trace, no scene


def test_paths_are_plotted_against_time_with_labelled_axes(tmp_path):
    """A HalfCheetah path spans ~30 m in x and ~0.1 m in z: plotted against time over each
    panel's own range, both coordinates fill their panels (the old x-z view was a flat line)."""
    from nsbench.viz.plots import HEIGHT, WIDTH
    from nsbench.viz.rerun_recorder import RerunRecorder

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="p", bc_dim=2,
                        behavior_length=5, trace_labels=("torso x (m)", "torso height z (m)"),
                        sample_times=np.linspace(10, 50, 5))
    record = fake_record(0)
    record.population.traces[..., 0] *= 30.0
    record.population.traces[..., 1] *= 0.1
    rec.on_generation(record)
    rec.close()
    for panel in ("torso_x_m", "torso_height_z_m"):
        strips = entity_columns(tmp_path / "recording.rrd", f"/paths/{panel}/population")["LineStrips2D:strips"][0]
        pts = np.concatenate([np.asarray(list(s)) for s in strips])
        assert np.ptp(pts[:, 0]) == pytest.approx(WIDTH * 40 / 50)
        assert np.ptp(pts[:, 1]) >= 0.6 * HEIGHT, panel  # the values fill most of the panel (margins: 1/6 each)
        ticks = entity_columns(tmp_path / "recording.rrd", f"/paths/{panel}/ticks")["Points2D:labels"][0]
        assert "50 s" in list(ticks)


def _episode(scene_model, steps=30, seed=0):
    """A plausible joint trajectory: the initial qpos plus a smooth random walk."""
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(scale=0.02, size=(steps + 1, scene_model.nq)), axis=0)
    return scene_model.qpos0[None, :] + walk


@pytest.mark.parametrize("env", ["hopper", "walker2d", "inverted_double_pendulum", "point_maze"])
def test_bodies_hold_every_geom_posed_by_mujoco_kinematics(tmp_path, env):
    """Every geom of the task's model is in the recording (the floor and a maze's walls and goal
    once, the rest per replayed episode), and a body's logged pose at a recorded step is MuJoCo's
    xpos/xquat for that qpos."""
    import mujoco

    from nsbench.run.build import make_evaluator
    from nsbench.viz.rerun_recorder import RerunRecorder
    from tests.helpers import smoke_config

    ev = make_evaluator(smoke_config(env=env))
    scene = ev.scene()
    model = scene.model
    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="b", bc_dim=ev.bc_dim,
                        behavior_length=ev.length, scene=scene, generations=3, bodies=2, bodies_stride=3)
    assert [g for g in range(3) if rec.wants_qpos(g)] == [0, 2]
    record = fake_record(2, length=ev.length)
    record.population.behaviors = np.zeros((6, ev.behavior_dim))
    record.centre.behaviors = np.zeros((1, ev.behavior_dim))
    record.archive = np.zeros((4, ev.behavior_dim))
    qpos = _episode(model)
    record.population.qpos = np.stack([qpos] * 6)
    record.centre.qpos = qpos[None]
    record.population.steps[:] = 30
    record.centre.steps[:] = 25  # the centre's episode ended earlier: poses up to its last step
    rec.on_generation(record)
    rec.close()
    rrd = tmp_path / "recording.rrd"
    rows = entity_rows(rrd)
    geoms = {p for p in rows if p.startswith("/bodies/g00002_centre/") and p.count("/") == 4}
    floors = {p for p in rows if p.startswith("/bodies/floor/")}
    shared = {p for p in rows if p.startswith("/bodies/walls/")}
    assert len(geoms) + len(floors) + len(shared) == model.ngeom
    assert bool(shared) == (env == "point_maze")
    assert {p for p in rows if p.startswith("/bodies/g00002_best/") and p.count("/") == 4} == \
        {p.replace("centre", "best") for p in geoms}
    data = mujoco.MjData(model)
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
        cols = entity_columns(rrd, f"/bodies/g00002_centre/{name}")
        steps = cols["episode_step"]
        assert list(steps) == [0, 3, 6, 9, 12, 15, 18, 21, 24, 25]
        for row, t in enumerate(steps):
            data.qpos[:] = qpos[t]
            mujoco.mj_kinematics(model, data)
            np.testing.assert_allclose(cols["Transform3D:translation"][row].ravel(), data.xpos[b], atol=1e-5)
            w, x, y, z = data.xquat[b]
            np.testing.assert_allclose(cols["Transform3D:quaternion"][row].ravel(), [x, y, z, w], atol=1e-5)


def test_sanitized_ids():
    from nsbench.viz.rerun_recorder import sanitize

    assert sanitize("env=hopper,method=ns_ae,novelty.hidden=[100,50],seed=0") == \
        "env_hopper_method_ns_ae_novelty.hidden_100_50_seed_0"


@pytest.mark.skipif(not Path("/usr/bin/chromium").exists(), reason="Debian's chromium is not installed")
def test_web_viewer_serves_a_recording_and_headless_chromium_renders_it(tmp_path):
    """scripts/screenshot_recording.py as the README uses it: the viewer has loaded the recording
    (its light panels, not the dark 'Loading' page) when the picture is taken."""
    pytest.importorskip("websockets")
    import importlib.util

    from matplotlib import image

    from nsbench.viz.rerun_recorder import RerunRecorder

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="web", bc_dim=2,
                        behavior_length=5)
    for g in range(5):
        rec.on_generation(fake_record(g))
    rec.close()
    spec = importlib.util.spec_from_file_location("screenshot", Path(__file__).parents[2] / "scripts" /
                                                  "screenshot_recording.py")
    shot_tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(shot_tool)
    shot = tmp_path / "shot.png"
    assert shot_tool.main([str(tmp_path / "recording.rrd"), str(shot), "--wait", "20", "--size", "1280,800"]) == 0
    pixels = image.imread(shot)[..., :3]
    assert pixels.shape[:2] == (800, 1280)
    assert pixels.mean() > 0.6 and pixels.std() > 0.02  # a drawn viewer; the loading page is near black




@pytest.mark.parametrize("generations,every", [(3, 1), (100, 1), (300, 3), (3000, 30)])
def test_every_auto_draws_about_a_hundred_generations_whatever_the_run_length(tmp_path, generations, every):
    from nsbench.viz.rerun_recorder import RerunRecorder, replay_generations

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="a", bc_dim=2,
                        behavior_length=5, every="auto", generations=generations)
    rec.close()
    assert rec.every == every
    replays = replay_generations(generations, 8)
    assert replays[0] == 0 and replays[-1] == generations - 1 and len(replays) == min(8, generations)


def test_each_scalar_view_holds_one_scale_and_no_legend_over_its_lines():
    """In the README's screenshot novelty's mean lay flat under its max (100x larger) and the
    legends covered lines: every metric is drawn by exactly one view, the two novelty series by
    different ones, and no view draws a legend inside its plot."""
    import rerun.blueprint as rrb

    from nsbench.core.metrics import PANELS
    from nsbench.viz.rerun_recorder import blueprint

    views = []

    def walk(container):
        for item in getattr(container, "contents", None) or []:
            if isinstance(item, rrb.TimeSeriesView):
                views.append(item)
            walk(item)

    walk(blueprint([("/paths/torso_x_m", "torso x (m)")]).root_container)
    drawn_by = {f"/metrics/{panel}/{k}": [str(v.origin) for v in views
                                          if f"/metrics/{panel}/{k}".startswith(str(v.origin))]
                for panel, names in PANELS.items() for k in names}
    assert all(len(v) == 1 for v in drawn_by.values()), drawn_by
    assert drawn_by["/metrics/novelty/novelty_mean"] != drawn_by["/metrics/novelty/novelty_max"]
    assert all(list(v.properties["PlotLegend"].visible.as_arrow_array().to_pylist()) == [False] for v in views)
