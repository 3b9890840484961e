"""The bench measures what it says: the floor replays nsbench's very trajectories, and the
run's memory includes its worker processes. (Its timings are printed by `make bench`, never
asserted here.)"""

import json
import subprocess
import sys
import time

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from nsbench.bench.evaluation import record_controls
from nsbench.bench.timing import tree_rss_mib
from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec


@pytest.mark.parametrize("gym_id,kwargs", [("HalfCheetah-v5", {}), ("Hopper-v5", {"terminate_when_unhealthy": False})])
def test_floor_replays_the_trajectories_nsbench_ran(gym_id, kwargs):
    task = TaskSpec("t", gym_id, 60, "forward_offset_xz", "root_xz", {}, kwargs)
    ev = PopulationEvaluator(task, behavior_length=10, backend="mujoco")
    params = np.random.default_rng(0).normal(scale=0.3, size=(4, ev.policy.n_params))
    seeds = [5, 6, 7, 8]
    state0, controls = record_controls(ev, params, seeds)
    final_qpos = ev.vec.qpos(np.arange(4)).copy()  # where nsbench's own episodes ended
    assert np.abs(controls).sum(axis=(1, 2)).min() > 0  # every member's actions were captured

    model, fs = ev.vec.model, ev.vec.frame_skip
    with rollout.Rollout(nthread=2) as r:
        state, _ = r.rollout(model, [mujoco.MjData(model) for _ in range(2)], state0,
                             np.repeat(controls, fs, axis=1))
    replayed_qpos = state[:, -1, 1:1 + model.nq]  # FULLPHYSICS state: time, then qpos
    np.testing.assert_allclose(replayed_qpos, final_qpos, rtol=0, atol=1e-9)


def test_run_memory_counts_the_worker_processes():
    before = tree_rss_mib()
    child = subprocess.Popen([sys.executable, "-c", "import time; x = bytearray(300 * 2**20); x[::4096] = b'1' * "
                              "len(x[::4096]); print('ready', flush=True); time.sleep(30)"], stdout=subprocess.PIPE,
                             text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(0.1)
        assert tree_rss_mib() - before > 250
    finally:
        child.kill()
        child.wait()


def test_novelty_part_writes_the_json_the_report_reads(tmp_path):
    from nsbench.analysis import novelty_cost

    proc = subprocess.run([sys.executable, "-m", "nsbench.bench", "--parts", "novelty", "--novelty-sizes", "100,1000", "--novelty-fleet", "3",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    cost = novelty_cost.read((tmp_path / "novelty.json").read_text())
    assert cost["size"].tolist() == [100, 1000] and (cost[["knn_ms", "ae_ms", "seq_ae_ms"]] > 0).all().all()
    fleet = json.loads((tmp_path / "novelty_fleet.json").read_text())["rows"]  # a fleet's novelty, alone vs together
    assert [(r["kind"], r["runs"]) for r in fleet] == [("ae", 3), ("seq_ae", 3)] and fleet[0]["together_s"] > 0
    assert fleet[1]["one_batch_s"] > 0


def test_a_bad_part_is_one_line_naming_it():
    proc = subprocess.run([sys.executable, "-m", "nsbench.bench", "--parts", "speed"], capture_output=True, text=True)
    assert proc.returncode == 2 and "'speed'" in proc.stderr and "generation, kernels, evaluation, novelty" in proc.stderr


def test_mjx_projection_adds_up_the_paper_sweeps_from_seconds_per_generation():
    """make bench-gpu's projection: seconds per 1000-step generation against worlds, interpolated
    (and extended past the largest fleet measured), times each sweep's fleets and generations."""
    from nsbench.bench import mjx

    per_world = 1e-3  # a machine whose generation costs 1 ms per world, at any size
    rows = [{"task": t, "worlds": k * 51, "horizon": 500, "s_per_gen": per_world * k * 51 / 2}
            for t in ("hopper", "half_cheetah") for k in (1, 10)]
    proj = mjx.project(rows, share=0.5)
    fig5 = (3 * 3000 * 20 * 51 + 3000 * 60 * 51) * per_world / 0.5 / 3600  # 60 runs: past the measured 10
    figs12 = (1000 + 2000 + 2000 + 3000 + 2000) * 25 * 51 * per_world / 0.5 / 3600  # Walker2d too
    assert proj["fig5_paper_h"] == pytest.approx(fig5)
    assert proj["figs1_2_paper_h"] == pytest.approx(figs12)


def test_mjx_projection_without_a_task_measured_is_none_not_a_guess():
    from nsbench.bench import mjx

    rows = [{"task": "half_cheetah", "worlds": 51, "horizon": 100, "s_per_gen": 1.0}]
    proj = mjx.project(rows, share=0.0)
    assert proj["fig5_paper_h"] is None and proj["figs1_2_paper_h"] is None  # Hopper was not measured


def test_the_fig5_target_is_its_steps_over_two_hours():
    """120 Hopper runs x 3000 generations x 51 episodes x 1000 steps = 1.836e10 in 7200 s."""
    from nsbench.bench import mjx

    assert mjx.fig5_target() == pytest.approx(1.836e10 / 7200) == pytest.approx(2.55e6)
    assert mjx.fig5_target(hours=4) == pytest.approx(1.275e6)


def test_kernels_part_times_each_policy_in_processes_of_its_own():
    """pinned and native are chosen when numpy loads, so each is timed in its own processes, and
    each row says which kernels its two sides ran."""
    from nsbench.bench.kernels import bench_kernels

    (row,) = bench_kernels(methods=("es",), workers=1, generations=3, rounds=1,
                           overrides=("es.population=6", "env.max_episode_steps=50"))
    assert row["pinned_kernels"]["policy"] == "pinned" and row["native_kernels"]["policy"] == "native"
    assert row["pinned_over_native"] == row["pinned_s"] / row["native_s"] and row["native_s"] > 0


def test_startup_part_times_a_launch_to_its_first_generation_and_help(monkeypatch):
    """make bench's start-up: what run.json says of the process's first seconds, within its whole time."""
    from nsbench.bench import startup

    monkeypatch.setattr(startup, "CASES", {"smoke run": ["budget=smoke", "rerun=off"]})
    run, helped = startup.bench_startup(repeats=1)
    assert run["case"] == "smoke run" and 0.3 < run["startup_s"] < run["process_s"]
    assert helped["case"] == "--help" and 0 < helped["process_s"] < run["process_s"]
