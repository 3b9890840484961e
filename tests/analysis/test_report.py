"""The claims report: verdicts from intervals, claim 6 from the bench's timings file."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd

from nsbench.analysis import report


def test_report_marks_overlapping_intervals_inconclusive():
    rng = np.random.default_rng(0)
    finals = pd.DataFrame({"m": ["a"] * 5 + ["b"] * 5, "final": np.r_[rng.normal(10, 5, 5), rng.normal(11, 5, 5)]})
    row = report.compare(finals, {"m": "a"}, {"m": "b"}, ">", "a - b")
    assert row["ci_low"] < 0 < row["ci_high"] and row["verdict"] == "inconclusive"
    finals2 = pd.DataFrame({"m": ["a"] * 5 + ["b"] * 5, "final": np.r_[np.arange(100, 105), np.arange(5)]})
    assert report.compare(finals2, {"m": "a"}, {"m": "b"}, ">", "")["verdict"] == "holds"
    assert report.compare(finals2, {"m": "a"}, {"m": "b"}, "<", "")["verdict"] == "fails"
    assert report.verdict(-1, 1, "=") == "consistent (no effect detected)"


def test_claim_6_reads_the_bench_timings_and_says_when_there_are_none(tmp_path):
    assert report.novelty_cost(tmp_path / "novelty.json") is None
    assert "Not measured" in report.render("smoke", [], None, None)
    rows = [{"archive_size": n, "knn_score_ms": n / 1000, "ae_score_ms": 0.2, "ae_update_ms": 7.0}
            for n in (1000, 10000, 100000)]
    (tmp_path / "novelty.json").write_text(json.dumps({"part": "novelty", "rows": rows}))
    cost = report.novelty_cost(tmp_path / "novelty.json")
    assert cost["knn_ms"].tolist() == [1.0, 10.0, 100.0]
    assert "**holds**" in report.render("smoke", [], None, cost)


def test_drawing_a_report_never_imports_the_bench_or_the_cli():
    code = ("import sys, analysis.report, analysis.__main__; "
            "bad = [m for m in ('nsbench.bench', 'nsbench.cli', 'hydra') if m in sys.modules]; assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
