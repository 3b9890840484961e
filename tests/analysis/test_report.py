"""The claims report: claim 6 from the bench's timings, selection bias, the coverage of the sweeps
it read (verdicts themselves: test_verdicts.py)."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from nsbench.analysis import bias, novelty_cost, report


def test_claim_6_reads_the_bench_timings_and_says_when_there_are_none(tmp_path):
    assert novelty_cost.read(None) is None
    assert "Not measured" in report.render("smoke", [], None, None)
    rows = [{"archive_size": n, "knn_score_ms": n / 1000, "ae_score_ms": 0.2, "ae_update_ms": 7.0}
            for n in (1000, 10000, 100000)]
    (tmp_path / "novelty.json").write_text(json.dumps({"part": "novelty", "rows": rows}))
    cost = novelty_cost.read((tmp_path / "novelty.json").read_text())
    assert cost["knn_ms"].tolist() == [1.0, 10.0, 100.0]
    assert "**holds**" in report.render("smoke", [], None, cost)


def test_drawing_a_report_never_imports_the_bench_or_the_cli():
    code = ("import sys, analysis.report, analysis.__main__; "
            "bad = [m for m in ('nsbench.bench', 'nsbench.launch.cli', 'hydra') if m in sys.modules]; assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_selection_bias_judges_the_authors_ae_by_its_best_and_its_median_configuration():
    configs = pd.DataFrame([
        {"env": "hopper", "method": "ns_ae", "configurations": 12, "runs_per_configuration": 5,
         "best_final_mean": 2145.1, "median_final_mean": 1385.3},
        {"env": "hopper", "method": "ns_knn", "configurations": 1, "runs_per_configuration": 5,
         "best_final_mean": 1463.2, "median_final_mean": 1463.2}])
    row = bias.selection_bias(configs).iloc[0]
    assert row["configurations"] == "12 vs 1"
    assert row["by best AE configuration"] == pytest.approx(681.9)
    assert row["by median AE configuration"] == pytest.approx(-77.9)  # the sign flips
    text = report.render("smoke", [], None, None, bias=bias.selection_bias(configs))
    assert "Selection bias: the authors' runs" in text and "12 vs 1" in text


def test_nsbench_grid_best_and_median_configuration():
    rows = []
    for sp, level in ((0.25, 10.0), (0.5, 20.0), (1.0, 60.0)):
        for seed in range(2):
            rows += [{"env.name": "hopper", "method.name": "ns_ae", "novelty.sparsity": sp, "novelty.hidden": "100",
                      "seed": seed, "generation": g, "centre_return": level, "run_dir": f"/r/{sp}/{seed}"}
                     for g in range(10)]
    g = bias.grid_selection(pd.DataFrame(rows)).iloc[0]
    assert (g["configurations"], g["best configuration"], g["median configuration"]) == (3, 60.0, 20.0)


def test_both_variants_side_by_side():
    t = pd.DataFrame([{"comparison": "Hopper: NS-AE - NS-KNN", "difference": 5.0, "verdict": "holds"}])
    u = pd.DataFrame([{"comparison": "Hopper: NS-AE - NS-KNN", "difference": -1.0, "verdict": "inconclusive"}])
    both = report.side_by_side({"paper": [("1. AE beats kNN.", t)], "authors": [("1. AE beats kNN.", u)]})
    assert both.iloc[0][["paper", "authors"]].tolist() == ["holds", "inconclusive"]
    assert "side by side" in report.render("smoke", [], None, None, both=both)


def test_a_report_from_unfinished_sweeps_says_which_and_is_marked_partial(tmp_path):
    """The grid comes from the sweep's config, so a launch of only some points (or one that has not
    written its summary yet) cannot pass for the whole sweep."""
    from nsbench.analysis import data
    from nsbench.config.compose import expected_points

    seq = expected_points("seq_length", "smoke")
    assert len(seq) == 4 * 3 * 1  # methods x L x the smoke budget's one seed

    def done(sweep, names):
        for name in names:
            (tmp_path / "sweeps" / sweep / "smoke" / name).mkdir(parents=True)
            run = tmp_path / "sweeps" / sweep / "smoke" / name
            (run / "metrics.csv").write_text("generation,env_steps,centre_return,centre_steps,w,nonfinite_members,"
                                             "best_return\n0,10,1.0,10,1.0,0,1.0\n")  # a whole one-generation run
            (run / "run.json").write_text(json.dumps({"status": "complete", "generations_done": 1,
                                                      "final_performance": 1.0, "best_return": 1.0, "env_steps": 10}))

    done("archive_size", expected_points("archive_size", "smoke"))
    done("seq_length", seq[:5])
    (tmp_path / "sweeps" / "seq_length" / "smoke" / seq[5]).mkdir()  # started, never finished
    cov = data.sweep_coverage(data.Results(tmp_path), "smoke", ["archive_size", "seq_length", "sparsity"]
                              ).set_index("sweep")
    assert cov.loc["archive_size", ["grid_points", "complete_runs", "status"]].tolist() == [12, 12, "complete"]
    assert cov.loc["seq_length", ["grid_points", "complete_runs", "status"]].tolist() == [12, 5, "partial"]
    assert cov.loc["sparsity", "status"] == "not run"
    text = report.render("smoke", [], None, None, coverage=cov.reset_index())
    assert "**Partial report**: seq_length, sparsity are not complete" in text
    whole = report.render("smoke", [], None, None, coverage=cov.reset_index().iloc[:1])
    assert "Partial report" not in whole


def test_the_coverage_table_reports_a_launch_with_other_seeds_as_what_it_was(tmp_path):
    """A sweep launched with its seeds overridden: the grid is the launch's own (read from what it
    recorded), complete, and says how it was launched; its folders are the default launch's."""
    from nsbench.analysis import data
    from tests.helpers import run_cli

    run_cli("-m", "+sweep=archive_size", "budget=smoke", "rerun=off", "quiet=true", "budget.sweep_seeds='0,1'",
            "method=ns_knn", "novelty.archive_size=200", f"hydra.sweep.dir={tmp_path}/sweeps/archive_size/smoke")
    names = sorted(p.name for p in (tmp_path / "sweeps/archive_size/smoke").iterdir() if p.is_dir())
    assert names == ["method=ns_knn,novelty.archive_size=200,seed=0", "method=ns_knn,novelty.archive_size=200,seed=1"]
    cov = data.sweep_coverage(data.Results(tmp_path), "smoke", ["archive_size"]).iloc[0]
    assert (cov["grid_points"], cov["complete_runs"], cov["status"]) == (2, 2, "complete")
    assert "budget.sweep_seeds='0,1'" in cov["launched with"] and "method=ns_knn" in cov["launched with"]


def test_a_budget_that_defines_only_the_methods_sweep_reports_only_its_claims(tmp_path):
    """budget=long defines the methods sweep only (budget.sweeps): its report neither waits for
    nor marks partial the sweeps it leaves out, says why claims 3-5 are absent, and still reads a
    left-out sweep that was run at that budget anyway (nothing a user ran is dropped)."""
    from nsbench.analysis import data
    from nsbench.analysis.outputs import write_report
    from nsbench.config.compose import budget_sweeps
    from tests.helpers import run_cli

    assert budget_sweeps("long") == ["methods"]
    assert budget_sweeps("quick") == ["methods", "sparsity", "seq_length", "archive_size"]
    text = write_report(data.Results(tmp_path), "long", "paper", "paper")
    coverage = text.split("## The results this report read")[1].split("## ")[0]
    assert "| methods |" in coverage and "| sparsity |" not in coverage
    assert "_Not part of budget `long`: it does not define the sparsity sweep._" in text
    assert "_Not part of budget `long`: it does not define the archive_size sweep._" in text
    assert "_Not part of budget `long`" not in text.split("## 3.")[0]  # claims 1-2 are the budget's own
    (tmp_path / "sweeps" / "sparsity" / "long").mkdir(parents=True)  # a stray empty folder changes nothing
    assert write_report(data.Results(tmp_path), "long", "paper", "paper") == text
    run_cli("budget=smoke", "rerun=off", "quiet=true", "method=ns_ae", "generations=2",
            f"hydra.run.dir={tmp_path}/sweeps/sparsity/long/one_run")  # one run there anyway
    text = write_report(data.Results(tmp_path), "long", "paper", "paper")
    assert "| sparsity |" in text and "does not define the sparsity sweep" not in text
    assert "does not define the seq_length sweep" in text
    quick = write_report(data.Results(tmp_path), "quick", "paper", "paper")
    assert "_Not part of budget" not in quick and "does not define" not in quick



def test_the_report_counts_its_runs_by_the_kernels_they_were_computed_with():
    from nsbench.analysis import data
    from nsbench.core.kernels import label

    pinned = {"policy": "pinned", "family": "x86_64-v3"}
    wide = {"policy": "native", "blas": "openblas Haswell", "numpy_simd": "X86_V3 X86_V4", "torch_cpu": "AVX512"}
    runs = pd.DataFrame({"run_dir": ["a", "a", "b", "c", "d"],
                         "run_kernels": [label(pinned), label(pinned), label(pinned), label(wide), label(None)]})
    table = data.kernel_coverage({"methods": runs, "sparsity": pd.DataFrame()})
    assert table.to_dict("records") == [
        {"sweep": "methods", "kernels": "native (openblas Haswell, numpy X86_V3 X86_V4, torch AVX512)", "runs": 1},
        {"sweep": "methods", "kernels": "not recorded (before 2026-12-18)", "runs": 1},
        {"sweep": "methods", "kernels": "pinned (x86_64-v3)", "runs": 2}]
    text = report.render("quick", [], None, None, coverage=pd.DataFrame([{"sweep": "methods", "status": "complete"}]),
                         kernels=table)
    assert "| methods | pinned (x86_64-v3) | 2 |" in text


def test_a_claim_without_an_equivalence_margin_says_why_and_the_report_goes_on():
    """budget=smoke's 200-step Hopper has no per-step bound to rescale the authors' 1000-step ES
    final to: claim 5's AE row says it is not judged and why, where the report used to abort."""
    from nsbench.analysis import verdicts

    scale = pd.DataFrame([{"task": "hopper", "random": 30.0, "reference": float("nan"),
                           "reference from": "none: the authors' ES final is for 1000-step episodes"}])
    margin = report.margin_of("hopper", "5. AE buffer size", scale)
    assert margin != margin  # NaN
    row = {"test": "TOST", "n": 5, "seeds": "5 paired", "identical": False, "margin": margin}
    assert verdicts.verdict(row, float("nan"), float("nan"), "=") == (
        "not judged: no equivalence margin (hopper: none: the authors' ES final is for 1000-step episodes)")
