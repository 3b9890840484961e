"""A damaged run folder never changes a report: it is left out, named in the report and counted as
missing in its sweep's coverage; --strict fails in one line and writes nothing."""

import subprocess
import sys
import warnings

import pytest

from nsbench.analysis.__main__ import main
from nsbench.results import unpacking
from tests.helpers import ROOT

RUN = "sweeps/methods/quick/env=half_cheetah,method=es,seed=0"


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """The published quick bundle's runs as folders, and the report drawn from them unbroken."""
    root = tmp_path_factory.mktemp("published")
    unpacking.unpack(ROOT / "docs/results/quick.parquet", root)
    main(["report", "--budget", "quick", "--root", str(root)])
    return root, (root / "REPORT.md").read_text()


def test_a_run_whose_last_line_was_cut_is_left_out_and_named_and_the_sweep_is_partial(published):
    root, whole = published
    metrics = root / RUN / "metrics.csv"
    raw = metrics.read_bytes()
    metrics.write_bytes(raw[:-60])  # a partial copy: the end of the last line lost
    try:
        with pytest.warns(UserWarning, match="damaged") as said:
            main(["report", "--budget", "quick", "--root", str(root)])
        text = (root / "REPORT.md").read_text()
    finally:
        metrics.write_bytes(raw)
        (root / "REPORT.md").write_text(whole)
    shown = [warnings.formatwarning(w.message, w.category, w.filename, w.lineno) for w in said if "damaged" in str(w.message)]
    assert shown and all(s.startswith("analysis: warning: ") and s.count("\n") == 1 and str(metrics) in s for s in shown)
    assert "## Runs left out as damaged" in text and f"`{root / RUN}`: {metrics}: its last line is cut" in text
    assert "**Partial report**: methods" in text
    # no number of the whole report is drawn from the cut line: the methods sweep's claims miss one run
    assert text != whole and "| methods | sweeps/methods/quick | 200 | 199 | partial |" in text


def test_strict_fails_in_one_line_naming_the_file_and_leaves_the_report_as_it_was(published):
    root, whole = published
    metrics = root / RUN / "metrics.csv"
    raw = metrics.read_bytes()
    metrics.write_bytes(b"\xff\xfe\x00garbage\x80")
    try:
        proc = subprocess.run([sys.executable, "-m", "nsbench.analysis", "report", "--budget", "quick", "--root",
                               str(root), "--strict"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    finally:
        metrics.write_bytes(raw)
    assert proc.returncode != 0
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"analysis: error: {metrics}: ")
    assert (root / "REPORT.md").read_text() == whole
