"""The committed figures and report are what the committed results bundle gives: regenerated
from docs/results/quick.parquet (no run, no sweep) and compared with docs/ byte for byte."""


import pytest
from nsbench.analysis import publish

from tests.helpers import ROOT

BUNDLE = ROOT / "docs" / "results" / "quick.parquet"
DOCS = ROOT / "docs"


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs")
    return out, publish.publish(BUNDLE, out, "quick")


def test_the_report_is_what_the_bundle_gives(regenerated):
    out, _ = regenerated
    assert (out / "REPORT_quick.md").read_text() == (DOCS / "REPORT_quick.md").read_text()


@pytest.mark.parametrize("figure", list(publish.FIGURES))
def test_each_committed_figure_table_is_what_the_bundle_gives(regenerated, figure):
    out, done = regenerated
    stem = publish.FIGURES[figure].format(budget="quick")
    committed = DOCS / f"{stem}.csv"
    if done[figure] == stem:
        assert committed.exists(), f"{figure} is publishable from the bundle: run make publish and commit {stem}.*"
        assert (out / f"{stem}.csv").read_bytes() == committed.read_bytes(), f"docs/{stem}.csv drifted: make publish"
    else:  # its runs are not (all) in the bundle yet: every page that shows it must say so
        for page in [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]:
            text = page.read_text()
            assert f"{stem}.png" not in text or f"`{stem}` is not yet from the published bundle" in text, \
                f"{page.relative_to(ROOT)} shows {stem}.png: {done[figure]}"
