"""`make figN BUDGET=smoke` end to end: runs the missing sweep points, draws, and a second call trains nothing."""

import subprocess

import pandas as pd
import pytest

from tests.helpers import ROOT


@pytest.mark.parametrize("target", ["fig5", "fig1"])
def test_make_figure_smoke_end_to_end_and_second_call_trains_nothing(tmp_path, target):
    cmd = ["make", target, "BUDGET=smoke", f"RESULTS={tmp_path}"]
    first = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert first.returncode == 0, first.stdout[-2000:] + first.stderr[-2000:]
    for ext in ("png", "pdf", "csv"):
        assert (tmp_path / "figures" / f"{target}.{ext}").stat().st_size > 0
    assert len(pd.read_csv(tmp_path / "figures" / f"{target}.csv")) > 0
    second = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert second.returncode == 0
    assert "complete: final performance" not in second.stdout + second.stderr
    assert (second.stdout + second.stderr).count("already complete") > 0


def test_make_fig_maze_smoke_keeps_every_members_end_and_draws_all_methods(tmp_path):
    """The maze figure end to end at the smoke budget: 5 methods x 5 seeds, each run folder with
    its behaviors.npz (3 generations x 6 members + the centre, x-y), one summary row per method."""
    import numpy as np

    from nsbench.behavior_log import read

    cmd = ["make", "fig-maze", "BUDGET=smoke", f"RESULTS={tmp_path}"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    runs = sorted((tmp_path / "sweeps" / "maze" / "smoke").glob("*method=*"))
    assert len(runs) == 25
    for run in runs:
        saved = read(run)
        assert saved["final"].shape == (3, 7, 2) and list(saved["generation"]) == [0, 1, 2]
        assert np.isfinite(saved["final"]).all()
    table = pd.read_csv(tmp_path / "figures" / "fig_maze.csv")
    assert list(table["method"]) == ["es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae"]
    assert (table["runs"] == 5).all()
    assert (tmp_path / "figures" / "fig_maze.png").stat().st_size > 0
