"""Figures and the report on synthetic results with known values; make fig5 end to end."""

import json
import subprocess
import warnings

import numpy as np
import pandas as pd
import pytest

from analysis import fig1, fig2, fig3, report, stats
from nsbench import results
from tests.conftest import ROOT


def synthetic_curves(tasks=("hopper", "half_cheetah"), methods=("ns_knn", "ns_ae"), seeds=3, gens=20):
    rows = []
    for t in tasks:
        for mi, m in enumerate(methods):
            for s in range(seeds):
                for g in range(gens):
                    rows.append({"env.name": t, "method.name": m, "seed": s, "generation": g,
                                 "centre_return": 10.0 * mi + s + 0.0 * g, "run_dir": f"/r/{t}/{m}/{s}"})
    return pd.DataFrame(rows)


def test_fig1_one_panel_per_task_one_line_per_method_with_known_values():
    fig, table = fig1.make(synthetic_curves())
    axes = [a for a in fig.axes if a.get_visible()]
    assert [a.get_title() for a in axes] == ["HalfCheetah", "Hopper"]
    for ax in axes:
        lines = ax.get_lines()
        assert [ln.get_label().split(" (")[0] for ln in lines] == ["NS-KNN", "NS-AE"]
        # seeds 0, 1, 2 -> mean 1 for NS-KNN, 11 for NS-AE, flat over generations
        np.testing.assert_allclose(lines[0].get_ydata(), 1.0)
        np.testing.assert_allclose(lines[1].get_ydata(), 11.0)
    assert set(table["method"]) == {"ns_knn", "ns_ae"} and (table["n_seeds"] == 3).all()


def test_fig2_overlays_the_authors_runs_labelled():
    from analysis.data import reference_curves

    df = synthetic_curves(tasks=("hopper",), methods=("es", "nsr_knn", "nsr_ae"))
    fig, table = fig2.make(df, reference=reference_curves())
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert sum("authors' runs, gym v2" in lab for lab in labels) == 3
    assert set(table["source"]) == {"nsbench", "authors (gym v2)"}
    assert table[table.source == "authors (gym v2)"]["generation"].max() <= 19


def test_fig3_boxes_and_points_match_the_table():
    rows = []
    for sp in (0.25, 0.5, 1.0):
        for h in ("100", "100,50"):
            for s in range(4):
                for g in range(10):
                    rows.append({"env.name": "hopper", "method.name": "ns_ae", "novelty.sparsity": sp,
                                 "novelty.hidden": h, "seed": s, "generation": g,
                                 "centre_return": 100 * sp + s, "run_dir": f"/r/{sp}/{h}/{s}"})
    fig, table = fig3.make(pd.DataFrame(rows))
    ax = fig.axes[0]
    assert len(table) == 6 and (table["n_seeds"] == 4).all()
    points = np.concatenate([c.get_offsets()[:, 1] for c in ax.collections])
    assert len(points) == 24
    np.testing.assert_allclose(sorted(points), sorted([100 * sp + s for sp in (0.25, 0.5, 1.0) for _ in "ab"
                                                       for s in range(4)]))
    assert table.set_index(["x_value", "novelty.hidden"]).loc[(0.5, "100"), "median"] == pytest.approx(51.5)


def test_report_marks_overlapping_intervals_inconclusive():
    rng = np.random.default_rng(0)
    finals = pd.DataFrame({"m": ["a"] * 5 + ["b"] * 5, "final": np.r_[rng.normal(10, 5, 5), rng.normal(11, 5, 5)]})
    row = report.compare(finals, {"m": "a"}, {"m": "b"}, ">", "a - b")
    assert row["ci_low"] < 0 < row["ci_high"] and row["verdict"] == "inconclusive"
    finals2 = pd.DataFrame({"m": ["a"] * 5 + ["b"] * 5, "final": np.r_[np.arange(100, 105), np.arange(5)]})
    assert report.compare(finals2, {"m": "a"}, {"m": "b"}, ">", "")["verdict"] == "holds"
    assert report.compare(finals2, {"m": "a"}, {"m": "b"}, "<", "")["verdict"] == "fails"
    assert report.verdict(-1, 1, "=") == "consistent (no effect detected)"


def test_bootstrap_is_deterministic():
    x = np.arange(10.0)
    assert stats.bootstrap_ci(x) == stats.bootstrap_ci(x)
    assert stats.iqm([1, 2, 3, 4, 100, -100, 2.5, 2.5]) == pytest.approx(2.5)


def test_half_written_run_is_skipped_with_a_warning_naming_it(tmp_path):
    from tests.conftest import run_cli

    good = tmp_path / "good"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={good}")
    bad = tmp_path / "bad"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={bad}")
    info = json.loads((bad / "run.json").read_text())
    info["status"] = "running"
    (bad / "run.json").write_text(json.dumps(info))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = results.load(tmp_path)
    assert set(df["run_dir"]) == {str(good)}
    assert any(str(bad) in str(w.message) for w in caught)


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
