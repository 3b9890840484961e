"""python -m nsbench.analysis (or nsbench-analysis) {fig1..fig5,fig_aggregate,fig_maze,validate,report} [--results DIR ...] [--budget B] [--out DIR]
                    [--variant paper|authors] [--final paper|authors]

Draws from existing results only (make figN runs the missing sweep points first). --variant
picks the runs of one variant (a sweep folder may hold both); --final picks the definition of
final performance (authors: their box plots' value).
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import sys
from pathlib import Path

import matplotlib.pyplot as plt
from nsbench.analysis import data, fig_aggregate, report

FIGURES = ["fig1", "fig2", "fig3", "fig4", "fig5", "fig_aggregate", "validate", "fig_maze"]


REPORT_SWEEPS = ("methods", "sparsity", "seq_length", "archive_size")


def sweep_dirs(sweeps, budget, root="results"):
    return [Path(root) / "sweeps" / s / budget for s in sweeps]


def load_metrics(dirs) -> "data.pd.DataFrame":
    missing = [str(d) for d in dirs if not Path(d).exists()]
    if missing:
        raise SystemExit(f"analysis: error: no results at {', '.join(missing)} (run the sweep first, "
                         "e.g. make fig1)")
    return data.load_runs(*dirs, per="generation")


def draw(name: str, dirs, out: Path, variant: str = "paper", final: str = "paper") -> Path:
    mod = importlib.import_module(f"nsbench.analysis.{name}")
    metrics = load_metrics(dirs)
    options = {"final": final} if "final" in inspect.signature(mod.make).parameters else {}
    if name != "validate":  # the validation figure shows both variants side by side
        metrics = metrics[data.variant_of(metrics) == variant] if len(metrics) else metrics
    if metrics.empty:
        raise SystemExit(f"analysis: error: no complete {variant} runs under {', '.join(map(str, dirs))}")
    fig, table = mod.make(metrics, reference=getattr(mod, "reference", data.reference_curves)(), **options)
    out.mkdir(parents=True, exist_ok=True)
    stem = name if variant == "paper" else f"{name}_{variant}"
    for ext in ("png", "pdf"):
        fig.savefig(out / f"{stem}.{ext}", dpi=120)
    plt.close(fig)
    table.to_csv(out / f"{stem}.csv", index=False)
    print(f"{name}: {out / (stem + '.png')} (+ .pdf, .csv; {metrics['run_dir'].nunique()} runs)")
    return out / f"{stem}.png"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m nsbench.analysis")
    ap.add_argument("what", choices=FIGURES + ["report"])
    ap.add_argument("--results", nargs="*", help="result folders (default: results/sweeps/<sweep>/<budget>)")
    ap.add_argument("--budget", default="quick")
    ap.add_argument("--root", default="results", help="results root (sweeps/, figures/, REPORT.md)")
    ap.add_argument("--out", default=None, help="figure folder (default: <root>/figures)")
    ap.add_argument("--variant", default="paper", choices=["paper", "authors"],
                    help="whose behaviour: the paper's text (default) or the authors' code (variant=authors runs)")
    ap.add_argument("--final", default="paper", choices=["paper", "authors"],
                    help="final performance: the suite's definition (default) or the authors' box-plot value")
    args = ap.parse_args(argv)
    root = Path(args.root)
    out = Path(args.out) if args.out else root / "figures"
    if args.what in FIGURES:
        mod = importlib.import_module(f"nsbench.analysis.{args.what}")
        dirs = [Path(p) for p in args.results] if args.results else sweep_dirs(mod.SWEEPS, args.budget, root)
        draw(args.what, dirs, out, args.variant, args.final)
        return
    every, by_variant = {}, {}
    for sweep in REPORT_SWEEPS:
        d = root / "sweeps" / sweep / args.budget
        every[sweep] = data.load_runs(d, per="generation") if d.exists() else data.pd.DataFrame()
    for v in ("paper", "authors"):
        by_variant[v] = {k: (r[data.variant_of(r) == v] if len(r) else r) for k, r in every.items()}
    parts = by_variant[args.variant]
    tables = report.claims(parts["methods"], parts["sparsity"], parts["seq_length"], parts["archive_size"], args.final)
    other = "authors" if args.variant == "paper" else "paper"
    o = by_variant[other]
    both = (report.side_by_side({args.variant: tables, other: report.claims(o["methods"], o["sparsity"], o["seq_length"],
                                                                           o["archive_size"], args.final)})
            if any(len(r) for r in o.values()) else None)
    agg = report.aggregate(parts["methods"], args.final) if len(parts["methods"]) else None
    timings = root / "bench" / "novelty.json"
    grid = report.grid_selection(parts["sparsity"], args.final) if len(parts["sparsity"]) else None
    aggregate = fig_aggregate.tables(parts["methods"], args.final) if len(parts["methods"]) else None
    text = report.render(args.budget, tables, agg, report.novelty_cost(timings), str(timings), args.final, args.variant,
                         bias=report.selection_bias(data.reference_configurations()), grid=grid, aggregate=aggregate, both=both,
                         coverage=data.sweep_coverage(root, args.budget, REPORT_SWEEPS, args.variant))
    root.mkdir(parents=True, exist_ok=True)
    path = root / ("REPORT.md" if args.variant == "paper" else f"REPORT_{args.variant}.md")
    path.write_text(text)
    print(f"report: {path}")


if __name__ == "__main__":
    sys.exit(main())
