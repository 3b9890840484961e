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

    from nsbench.results.run_folder import read_behavior_arrays as read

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


def test_make_figures_at_a_budget_draws_the_figures_of_its_sweeps_and_its_report(tmp_path):
    """budget=long defines the methods sweep only: `make figures` draws Figs 1-2 and the aggregate
    from the published bundle and writes the report, where it used to stop at Fig 3's refusal."""
    from nsbench.launch.sweep_summary import budget_figures

    assert budget_figures("quick") == ["fig1", "fig2", "fig-aggregate", "fig3", "fig4", "fig5"]
    cmd = ["make", "figures", "BUDGET=long", "FROM=docs/results/long.parquet", f"RESULTS={tmp_path}"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    drawn = sorted(p.name for p in (tmp_path / "figures").glob("*.png"))
    assert drawn == ["fig1.png", "fig2.png", "fig_aggregate.png"]
    assert "## 1." in (tmp_path / "REPORT.md").read_text()


def test_the_figures_each_budget_draws_need_the_sweeps_the_makefile_gives_them():
    """sweep_summary.FIGURE_SWEEPS (what `make figures` picks by) against the Makefile's own
    prerequisites of each figure target, so the two cannot drift apart."""
    import re

    from nsbench.launch.sweep_summary import FIGURE_SWEEPS

    makefile = (ROOT / "Makefile").read_text()
    needs = {}
    for targets, sweeps in re.findall(r"^([\w -]+): \$\(call needs,([^)]*)\)", makefile, re.M):
        for target in targets.split():
            needs[target] = tuple(s.removeprefix("sweep-") for s in sweeps.split())
    assert {fig: needs[fig] for fig in FIGURE_SWEEPS} == FIGURE_SWEEPS
