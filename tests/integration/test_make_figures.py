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
