"""python -m analysis {fig1..fig5,report} [--results DIR ...] [--budget B] [--out DIR]

Draws from existing results only (make figN runs the missing sweep points first).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import matplotlib.pyplot as plt

from analysis import data, report

FIGURES = ["fig1", "fig2", "fig3", "fig4", "fig5"]


def sweep_dirs(sweeps, budget, root="results"):
    return [Path(root) / "sweeps" / s / budget for s in sweeps]


def load_metrics(dirs) -> "data.pd.DataFrame":
    missing = [str(d) for d in dirs if not Path(d).exists()]
    if missing:
        raise SystemExit(f"analysis: error: no results at {', '.join(missing)} (run the sweep first, "
                         "e.g. make fig1)")
    return data.load_runs(*dirs, per="generation")


def draw(name: str, dirs, out: Path) -> Path:
    mod = importlib.import_module(f"analysis.{name}")
    metrics = load_metrics(dirs)
    if metrics.empty:
        raise SystemExit(f"analysis: error: no complete runs under {', '.join(map(str, dirs))}")
    fig, table = mod.make(metrics, reference=data.reference_curves())
    out.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(out / f"{name}.{ext}", dpi=120)
    plt.close(fig)
    table.to_csv(out / f"{name}.csv", index=False)
    print(f"{name}: {out / (name + '.png')} (+ .pdf, .csv; {metrics['run_dir'].nunique()} runs)")
    return out / f"{name}.png"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis")
    ap.add_argument("what", choices=FIGURES + ["report"])
    ap.add_argument("--results", nargs="*", help="result folders (default: results/sweeps/<sweep>/<budget>)")
    ap.add_argument("--budget", default="quick")
    ap.add_argument("--root", default="results", help="results root (sweeps/, figures/, REPORT.md)")
    ap.add_argument("--out", default=None, help="figure folder (default: <root>/figures)")
    args = ap.parse_args(argv)
    root = Path(args.root)
    out = Path(args.out) if args.out else root / "figures"
    if args.what in FIGURES:
        mod = importlib.import_module(f"analysis.{args.what}")
        dirs = [Path(p) for p in args.results] if args.results else sweep_dirs(mod.SWEEPS, args.budget, root)
        draw(args.what, dirs, out)
        return
    parts = {}
    for sweep in ("methods", "sparsity", "seq_length", "archive_size"):
        d = root / "sweeps" / sweep / args.budget
        parts[sweep] = data.load_runs(d, per="generation") if d.exists() else data.pd.DataFrame()
    tables = report.claims(parts["methods"], parts["sparsity"], parts["seq_length"], parts["archive_size"])
    agg = report.aggregate(parts["methods"]) if len(parts["methods"]) else None
    timings = root / "bench" / "novelty.json"
    text = report.render(args.budget, tables, agg, report.novelty_cost(timings), str(timings))
    root.mkdir(parents=True, exist_ok=True)
    path = root / "REPORT.md"
    path.write_text(text)
    print(f"report: {path}")


if __name__ == "__main__":
    sys.exit(main())
