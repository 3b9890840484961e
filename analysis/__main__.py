"""python -m nsbench.analysis (or nsbench-analysis) {fig1..fig5,fig_aggregate,fig_maze,fig_conjectures,fig_tuning,
                    validate,report}
                    [--from BUNDLE.parquet | --root DIR | --results DIR ...] [--budget B] [--out DIR]
                    [--variant paper|authors] [--final paper|authors]
       python -m nsbench.analysis pack ROOT [ROOT|BUNDLE ...] -o BUNDLE.parquet [--fresh]
       python -m nsbench.analysis merge A.parquet B.parquet ... -o C.parquet
       python -m nsbench.analysis unpack BUNDLE.parquet [-o ROOT]
       python -m nsbench.analysis publish [--from docs/results/quick.parquet] [--docs docs]
       python -m nsbench.analysis power --protocol P.yaml --pilot A.parquet ... | study --protocol P.yaml [--look K]

Draws from existing results only (make figN runs the missing sweep points first): the run
folders under --root, or a results bundle (--from: nsbench.bundle), which gives the same figures
and report. --variant picks the runs of one variant (a sweep folder may hold both); --final picks
the definition of final performance (authors: their box plots' value).
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import sys
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
from nsbench.analysis import (conjectures, data, equal_tuning, fig_aggregate, novelty_cost, pressure, protocol, report,
                              robustness, walker2d)

from nsbench import bundle, packing, unpacking
from nsbench.atomic import atomic_write_text
from nsbench.integrity import DamagedRun

FIGURES = ["fig1", "fig2", "fig3", "fig4", "fig5", "fig_aggregate", "validate", "fig_maze", "fig_conjectures",
           "fig_tuning"]
BUNDLE_COMMANDS = ("pack", "merge", "unpack", "publish")
STUDY_COMMANDS = ("power", "study")
PUBLISHED_BUNDLE = "docs/results/quick.parquet"


def _error(message: str):
    raise SystemExit(f"analysis: error: {message}")


def load_metrics(source: data.Results, sweeps, budget: str, behaviors: bool = False) -> "data.pd.DataFrame":
    missing = [source.folder(s, budget) for s in sweeps if not source.has(s, budget)]
    if missing:
        _error(f"no results at {', '.join(missing)} in {source.where()}"
               + ("" if source.bundle else " (run the sweep first, e.g. make fig1)"))
    frames = [source.runs(s, budget, behaviors=behaviors) for s in sweeps]
    frames = [f for f in frames if len(f)]
    return data.pd.concat(frames, ignore_index=True) if frames else data.pd.DataFrame()


def draw(name: str, metrics, out: Path, variant: str = "paper", final: str = "paper", where: str = "",
         studies: dict | None = None) -> Path:
    """studies: the tuning studies, for a figure that draws them (fig_tuning)."""
    mod = importlib.import_module(f"nsbench.analysis.{name}")
    options = {"final": final} if "final" in inspect.signature(mod.make).parameters else {}
    if getattr(mod, "WANTS_STUDIES", False):
        options["studies"] = studies
    if name != "validate":  # the validation figure shows both variants side by side
        metrics = metrics[data.variant_of(metrics) == variant] if len(metrics) else metrics
    if metrics.empty:
        _error(f"no complete {variant} runs in {where}")
    fig, table = mod.make(metrics, reference=getattr(mod, "reference", data.reference_curves)(), **options)
    out.mkdir(parents=True, exist_ok=True)
    stem = name if variant == "paper" else f"{name}_{variant}"
    for ext in ("png", "pdf"):
        fig.savefig(out / f"{stem}.{ext}", dpi=120)
    plt.close(fig)
    table.to_csv(out / f"{stem}.csv", index=False)
    print(f"{name}: {out / (stem + '.png')} (+ .pdf, .csv; {metrics['run_dir'].nunique()} runs)")
    return out / f"{stem}.png"


def write_report(source: data.Results, budget: str, variant: str, final: str) -> str:
    from nsbench.sweep_grid import PAPER_SWEEPS  # claims 1-5; a budget defines all or some (budget.sweeps)
    from nsbench.sweep_summary import budget_sweeps

    every, by_variant = {}, {}
    for sweep in PAPER_SWEEPS:
        every[sweep] = source.runs(sweep, budget)
    defined = budget_sweeps(budget)  # a sweep the budget leaves out is read only where it has runs anyway
    read = [s for s in PAPER_SWEEPS if s in defined or len(every[s])]
    for v in ("paper", "authors"):
        by_variant[v] = {k: (r[data.variant_of(r) == v] if len(r) else r) for k, r in every.items()}
    parts = by_variant[variant]
    scale = _scale(parts)
    declared = protocol.for_budget(budget) if variant == "paper" else None  # the study's (conf/protocol)
    tables = report.claims(parts["methods"], parts["sparsity"], parts["seq_length"], parts["archive_size"], final,
                           scale, declared)
    if declared is not None and declared.confirmatory and not robustness.complete(parts["methods"], declared):
        # a confirmatory study shows no per-method numbers before its declared runs are in: its verdicts come
        # from the protocol at the looks, not from watching the runs arrive
        parts = {**parts, "methods": parts["methods"].iloc[0:0]}
    other = "authors" if variant == "paper" else "paper"
    o = by_variant[other]
    both = (report.side_by_side({variant: tables, other: report.claims(o["methods"], o["sparsity"], o["seq_length"],
                                                                     o["archive_size"], final, _scale(o))})
            if any(len(r) for r in o.values()) else None)
    agg = report.aggregate(parts["methods"], final) if len(parts["methods"]) else None
    where = bundle.BENCH_FILES["novelty"]
    grid = report.grid_selection(parts["sparsity"], final) if len(parts["sparsity"]) else None
    aggregate = fig_aggregate.tables(parts["methods"], final) if len(parts["methods"]) else None
    text = report.render(budget, tables, agg, novelty_cost.read(source.bench("novelty"), where), where, final,
                         variant, bias=report.selection_bias(data.reference_configurations()), grid=grid,
                         aggregate=aggregate, both=both,
                         coverage=data.sweep_coverage(source, budget, read, variant), scale=scale,
                         kernels=data.kernel_coverage({s: every[s] for s in read}), protocol=declared,
                         left_out=[s for s in PAPER_SWEEPS if s not in read], pressure=pressure.table(parts["methods"]),
                         walker2d=(walker2d.authors_table(), walker2d.nsbench_table(parts["methods"], final)),
                         conjectures=_conjectures(source, budget, variant, final, scale),
                         tuning=_tuning(source, budget, variant, final, parts["methods"]))
    more = robustness.section(parts["methods"], declared, report._md) + damaged_section(source)
    return text + "\n".join(more) + ("\n" if more else "")


def damaged_section(source: data.Results) -> list[str]:
    """The runs the report read around: complete runs whose files are not what they wrote."""
    if not source.left_out:
        return []
    return ["## Runs left out as damaged", "",
            f"{len(source.left_out)} complete run(s) under {source.where()} have files that are not what the run wrote "
            "(nsbench/integrity.py), so no number above uses them and their sweeps count as partial in the coverage "
            "table. Relaunching the sweep computes them again and keeps the damaged files beside the new ones "
            "(`*.damaged-<time>`); `--strict` fails instead.", "",
            *[f"- `{d}`: {why}" for d, why in sorted(source.left_out.items())], ""]


def _tuning(source: data.Results, budget: str, variant: str, final: str, methods) -> tuple | None:
    """The equal-tuning section's (chosen configurations, claims), or None where nothing was tuned."""
    found = equal_tuning.studies(source, budget)
    tuned = source.runs(equal_tuning.TUNED, budget) if source.has(equal_tuning.TUNED, budget) else data.pd.DataFrame()
    tuned = tuned[data.variant_of(tuned) == variant] if len(tuned) else tuned
    if not found or not len(tuned):
        return None
    return equal_tuning.chosen(found), equal_tuning.claims(tuned, methods, final), equal_tuning.incomplete(source, budget)


def _conjectures(source: data.Results, budget: str, variant: str, final: str, scale) -> tuple | None:
    """The conjectures section's (verdicts, means), or None where the sweep was not run."""
    runs = source.runs(conjectures.SWEEP, budget) if source.has(conjectures.SWEEP, budget) else data.pd.DataFrame()
    runs = runs[data.variant_of(runs) == variant] if len(runs) else runs
    if not len(runs):
        return None
    anchors = scale.set_index("task") if scale is not None else None
    random = anchors.loc[conjectures.TASK, "random"] if anchors is not None and conjectures.TASK in anchors.index \
        else None
    return conjectures.table(runs, final, random), conjectures.per_method(runs, final), conjectures.means(runs, final)


def _scale(parts: dict):
    """The normalisation anchors of every task these runs cover (aggregates.anchors)."""
    from nsbench.analysis import aggregates

    frames = [r[r["generation"] == 0] for r in ([parts["methods"]] if len(parts["methods"]) else parts.values())
              if len(r)]  # the methods sweep's, as the aggregates use, where it ran
    if not frames:
        return None
    return aggregates.anchors(data.pd.concat(frames, ignore_index=True), data.reference_configurations())


def bundle_main(argv) -> None:
    ap = argparse.ArgumentParser(prog="python -m nsbench.analysis")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pack", help="every complete run under the folders (and bundles) into one bundle")
    p.add_argument("sources", nargs="+", help="results roots (e.g. results) or bundles to add")
    p.add_argument("-o", "--out", required=True, help="the bundle (*.parquet); an existing one is added to")
    p.add_argument("--fresh", action="store_true", help="replace an existing bundle instead of adding to it")
    p.add_argument("--include", action="append", default=[],
                   help="only run folders matching this glob, relative to the root (repeatable), e.g. 'sweeps/*/quick/*'")
    m = sub.add_parser("merge", help="several bundles into one")
    m.add_argument("bundles", nargs="+")
    m.add_argument("-o", "--out", required=True)
    u = sub.add_parser("unpack", help="a bundle's runs as run folders (a relaunched sweep then skips them)")
    u.add_argument("bundle")
    u.add_argument("-o", "--out", default="results", help="results root to write into (default: results)")
    pub = sub.add_parser("publish", help="docs/'s figures and report regenerated from the published bundle")
    pub.add_argument("--from", dest="bundle", default=PUBLISHED_BUNDLE)
    pub.add_argument("--docs", default="docs")
    pub.add_argument("--budget", default="quick")
    args = ap.parse_args(argv)
    if args.command == "publish":
        from nsbench.analysis import publish

        if not Path(args.bundle).exists():
            _error(f"--from {args.bundle}: no such file")
        try:
            bundle.metadata(args.bundle)  # a plain Parquet file or a damaged one: one line, nothing written
            done = publish.publish(Path(args.bundle), Path(args.docs), args.budget)
        except bundle.BundleError as exc:
            _error(str(exc))
        for figure, what in done.items():
            print(f"publish: {figure}: {what}")
        return
    out = getattr(args, "out", None)
    if args.command in ("pack", "merge") and not bundle.is_bundle(out):
        _error(f"-o {out}: a bundle's name ends in {bundle.SUFFIX}")
    try:
        if args.command == "pack":
            path = packing.pack(args.sources, out, onto=not args.fresh, include=args.include)
        elif args.command == "merge":
            path = packing.merge(args.bundles, out)
        else:
            n = unpacking.unpack(args.bundle, out)
            print(f"unpack: {n} run folders written under {out}")
            return
    except (bundle.BundleError, ValueError) as exc:
        _error(str(exc))
    runs = bundle.tidy(path, per="run")
    print(f"{args.command}: {path} ({len(runs)} runs, {path.stat().st_size / 1e6:.2f} MB)")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else list(argv)
    warnings.formatwarning = lambda message, *_, **__: f"analysis: warning: {message}\n"  # one line each
    if argv and argv[0] in BUNDLE_COMMANDS:
        return bundle_main(argv)
    if argv and argv[0] in STUDY_COMMANDS:  # a study's power before its runs, and its runs
        from nsbench.analysis import study

        return study.main(argv)
    ap = argparse.ArgumentParser(prog="python -m nsbench.analysis")
    ap.add_argument("what", choices=FIGURES + ["report", *BUNDLE_COMMANDS])
    ap.add_argument("--results", nargs="*", help="result folders (default: results/sweeps/<sweep>/<budget>)")
    ap.add_argument("--budget", default="quick")
    ap.add_argument("--root", default="results", help="results root (sweeps/, figures/, REPORT.md)")
    ap.add_argument("--from", dest="bundle", default=None,
                    help="a results bundle (*.parquet) to read instead of the run folders under --root")
    ap.add_argument("--out", default=None, help="figure folder (default: <root>/figures)")
    ap.add_argument("--variant", default="paper", choices=["paper", "authors"],
                    help="whose behaviour: the paper's text (default) or the authors' code (variant=authors runs)")
    ap.add_argument("--final", default="paper", choices=["paper", "authors"],
                    help="final performance: the suite's definition (default) or the authors' box-plot value")
    ap.add_argument("--strict", action="store_true", help="fail on a damaged run folder instead of leaving it out")
    args = ap.parse_args(argv)
    if args.bundle and not bundle.is_bundle(args.bundle):
        _error(f"--from {args.bundle}: a results bundle's name ends in {bundle.SUFFIX}")
    if args.bundle and not Path(args.bundle).exists():
        _error(f"--from {args.bundle}: no such file")
    root = Path(args.root)
    source = data.Results(root, args.bundle, strict=args.strict)
    out = Path(args.out) if args.out else root / "figures"
    try:
        if args.what in FIGURES:
            mod = importlib.import_module(f"nsbench.analysis.{args.what}")
            behaviors = args.what == "fig_maze"
            if args.results:
                metrics = data.results.load(*args.results, behaviors=behaviors, strict=args.strict)
                where = ", ".join(args.results)
            else:
                metrics, where = load_metrics(source, mod.SWEEPS, args.budget, behaviors), source.where()
            draw(args.what, metrics, out, args.variant, args.final, where, equal_tuning.studies(source, args.budget)
                 if getattr(mod, "WANTS_STUDIES", False) else None)
            return
        text = write_report(source, args.budget, args.variant, args.final)
    except (bundle.BundleError, DamagedRun) as exc:
        _error(str(exc))
    path = root / ("REPORT.md" if args.variant == "paper" else f"REPORT_{args.variant}.md")
    try:
        root.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)  # a full disk leaves the old report whole, never half of the new one
    except OSError as exc:
        _error(f"{path}: the report could not be written ({exc.strerror or exc}); the old one, if any, is unchanged")
    print(f"report: {path}")


if __name__ == "__main__":
    sys.exit(main())
