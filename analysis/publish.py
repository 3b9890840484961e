"""The committed figures and report (docs/), regenerated from the published results bundle
(docs/results/quick.parquet): `python -m nsbench.analysis publish` (make publish). A figure is
published only once every sweep it draws is complete in the bundle, so a committed figure never
rests on part of its grid; the report is always written and says itself what it read. The test
tests/analysis/test_publish.py regenerates everything and compares it with docs/ byte for byte.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from nsbench.analysis import data, equal_tuning

# figure -> the file stem it has in docs/ ({stem}.png, {stem}.csv); {budget} is filled in
FIGURES = {"fig1": "fig1_{budget}", "fig2": "fig2_{budget}", "fig3": "fig3_{budget}", "fig4": "fig4_{budget}",
           "fig5": "fig5_{budget}", "fig_aggregate": "fig_aggregate_{budget}", "fig_maze": "fig_maze_{budget}",
           "fig_conjectures": "fig_conjectures_{budget}", "fig_tuning": "fig_tuning_{budget}", "validate": "validate_{budget}"}
REPORT = "REPORT_{budget}.md"


def sweeps_of(figure: str) -> list[str]:
    return list(importlib.import_module(f"nsbench.analysis.{figure}").SWEEPS)


def incomplete(source: data.Results, figure: str, budget: str) -> list[str]:
    """The sweeps of a figure that the source does not hold complete (their recorded grids); a
    figure that knows its own completeness (fig_tuning: studies and evaluations) says it."""
    mod = importlib.import_module(f"nsbench.analysis.{figure}")
    if hasattr(mod, "incomplete"):
        return mod.incomplete(source, budget)
    cov = data.sweep_coverage(source, budget, sweeps_of(figure), "paper")
    if figure == "validate":  # both variants side by side
        other = data.sweep_coverage(source, budget, sweeps_of(figure), "authors")
        cov = cov.assign(status=[s if s == o else "partial" for s, o in zip(cov["status"], other["status"])])
    return list(cov.loc[cov["status"] != "complete", "sweep"])


def publish(bundle_path: Path, docs: Path, budget: str = "quick") -> dict:
    """Every publishable figure and the report into `docs`; returns {figure: stem written, or the
    reason it was not}."""
    from nsbench.analysis.outputs import draw, load_metrics, write_report
    from nsbench.config.compose import budget_sweeps
    from nsbench.config.sweep_grid import PAPER_SWEEPS

    source = data.Results(docs / "_unused_root", bundle_path)
    docs.mkdir(parents=True, exist_ok=True)
    done, defined = {}, budget_sweeps(budget)
    for figure, stem in FIGURES.items():
        stem = stem.format(budget=budget)
        short = incomplete(source, figure, budget)
        undefined = [s for s in short if s in PAPER_SWEEPS and s not in defined and not source.has(s, budget)]
        if undefined:
            done[figure] = f"not published: budget {budget} does not define {', '.join(undefined)} (budget.sweeps)"
            continue
        if short:
            done[figure] = f"not published: {', '.join(short)} not complete in {bundle_path}"
            continue
        metrics = load_metrics(source, sweeps_of(figure), budget, behaviors=figure == "fig_maze")
        tmp = docs / f".{figure}"
        draw(figure, metrics, tmp, where=str(bundle_path), studies=equal_tuning.studies(source, budget),
             formats=("png",))  # docs/ keeps the PNG and the table
        for ext in ("png", "csv"):
            (tmp / f"{figure}.{ext}").replace(docs / f"{stem}.{ext}")
        for leftover in tmp.iterdir():
            leftover.unlink()
        tmp.rmdir()
        done[figure] = stem
    (docs / REPORT.format(budget=budget)).write_text(write_report(source, budget, "paper", "paper"))
    done["report"] = REPORT.format(budget=budget)
    return done
