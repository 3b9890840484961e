"""The committed figures and reports are what the committed results bundles give: each budget's
regenerated from docs/results/<budget>.parquet (no run, no sweep) and compared with docs/ byte
for byte."""


import pytest
from nsbench.analysis import publish

from tests.helpers import ROOT

DOCS = ROOT / "docs"
BUDGETS = ["quick", "long", "paper"]  # one bundle each (make pack BUDGET=...); paper: the confirmatory study, as its runs arrive


def _shallow() -> bool:
    import subprocess

    out = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--is-shallow-repository"], capture_output=True, text=True)
    return out.stdout.strip() == "true"


@pytest.fixture(scope="module", params=BUDGETS)
def regenerated(request, tmp_path_factory):
    budget = request.param
    from nsbench.analysis import protocol

    declared = protocol.for_budget(budget)
    if declared is not None and declared.confirmatory and _shallow():  # .ci/run deepens the clone where it can
        pytest.skip(f"{budget}: a shallow clone lacks the runs' commits its audit trail reads (analysis/audit.py)")
    out = tmp_path_factory.mktemp(f"docs_{budget}")
    return budget, out, publish.publish(DOCS / "results" / f"{budget}.parquet", out, budget)


def test_the_report_is_what_the_bundle_gives(regenerated):
    budget, out, _ = regenerated
    name = publish.REPORT.format(budget=budget)
    assert (DOCS / name).exists(), f"docs/{name}: run make publish BUDGET={budget} and commit it"
    assert (out / name).read_text() == (DOCS / name).read_text(), f"docs/{name} drifted: make publish BUDGET={budget}"


@pytest.mark.parametrize("figure", list(publish.FIGURES))
def test_each_committed_figure_table_is_what_the_bundle_gives(regenerated, figure):
    budget, out, done = regenerated
    stem = publish.FIGURES[figure].format(budget=budget)
    committed = DOCS / f"{stem}.csv"
    if done[figure] == stem:
        assert committed.exists(), f"{figure} is publishable from the bundle: run make publish and commit {stem}.*"
        assert (out / f"{stem}.csv").read_bytes() == committed.read_bytes(), f"docs/{stem}.csv drifted: make publish"
    else:  # its runs are not (all) in the bundle yet: every page that shows it must say so
        for page in [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]:
            text = page.read_text()
            assert f"{stem}.png" not in text or f"`{stem}` is not yet from the published bundle" in text, \
                f"{page.relative_to(ROOT)} shows {stem}.png: {done[figure]}"
