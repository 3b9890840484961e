"""Recordings as a user makes them: `rerun=save`, `rerun=off`, `rerun=spawn` without a display."""

import os
import subprocess
import sys

from tests.helpers import ROOT, entity_rows, run_cli


def test_smoke_run_with_save_writes_recording(tmp_path):
    d = tmp_path / "run"
    run_cli("budget=smoke", "method=ns_knn", "env=hopper", "rerun=save", f"hydra.run.dir={d}")
    rrd = d / "recording.rrd"
    assert rrd.stat().st_size > 0
    rows = entity_rows(rrd)
    assert rows["/metrics/returns/centre_return"] == 3 and rows["/paths/torso_x_m/population"] == 3
    # the 3-D replay of the last generation: the floor once, the other geoms of Hopper's model
    geoms = [p for p in rows if p.startswith("/bodies/g00002_centre/") and p.count("/") == 4]
    assert len(geoms) + len([p for p in rows if p.startswith("/bodies/floor/")]) == 5
    assert rows["/bodies/g00002_best/torso"] > 1  # poses over the episode_step timeline


def test_rerun_off_writes_nothing_and_never_imports_rerun(tmp_path):
    code = (
        "import sys; from tests.helpers import smoke_config; from nsbench.run.runner import run; "
        f"run(smoke_config(rerun='off'), {str(tmp_path)!r}); "
        "assert not any(m == 'rerun' or m.startswith('rerun.') for m in sys.modules), 'rerun imported'"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True)
    assert (tmp_path / "run.json").exists() and not list(tmp_path.glob("*.rrd"))


def test_spawn_without_display_says_so_and_run_goes_on(tmp_path):
    env_no_display = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    d = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "nsbench", "budget=smoke", "rerun=spawn", f"hydra.run.dir={d}"],
                          cwd=ROOT, env=env_no_display, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    warn = [ln for ln in proc.stdout.splitlines() if "rerun=spawn" in ln]
    assert len(warn) == 1 and "rerun=save" in warn[0] and "rerun=serve" in warn[0]
    assert (d / "recording.rrd").stat().st_size > 0


def test_a_resumed_run_keeps_its_earlier_recording_and_adds_a_segment_of_the_same_recording(tmp_path):
    """A resume once replaced recording.rrd, losing the generations before it."""
    import pytest

    from nsbench.run import runner
    from tests.helpers import CrashAt, entity_rows, smoke_config

    cfg = smoke_config(env="inverted_pendulum", method="es", generations=8, checkpoint_every=1)
    cfg["rerun"] = {**cfg["rerun"], "mode": "save", "every": 1}
    with pytest.raises(RuntimeError):
        runner.run(cfg, tmp_path, extra_callbacks=[CrashAt(3)])
    first = (tmp_path / "recording.rrd").read_bytes()
    assert runner.run(cfg, tmp_path)["status"] == "complete"
    assert (tmp_path / "recording.rrd").read_bytes() == first  # the earlier piece's recording, untouched
    later = tmp_path / "recording.from-4.rrd"  # checkpointed after generation 3: resumed at 4
    before, after = entity_rows(tmp_path / "recording.rrd"), entity_rows(later)
    centre = "/metrics/returns/centre_return"
    assert (before[centre], after[centre]) == (4, 8 - 4)  # generations 0-3, then 4-7: the whole run between them
