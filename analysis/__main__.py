"""python -m nsbench.analysis (or nsbench-analysis) {fig1..fig5,fig_aggregate,fig_maze,fig_conjectures,fig_tuning,
                    validate,report}
                    [--from BUNDLE.parquet | --root DIR | --results DIR ...] [--budget B] [--out DIR]
                    [--variant paper|authors] [--final paper|authors]
       python -m nsbench.analysis pack ROOT [ROOT|BUNDLE ...] -o BUNDLE.parquet [--fresh | --replace] [--include GLOB]
       python -m nsbench.analysis merge A.parquet B.parquet ... -o C.parquet
       python -m nsbench.analysis unpack BUNDLE.parquet [-o ROOT] [--leave-out-recorded KERNELS]
       python -m nsbench.analysis publish [--from docs/results/quick.parquet] [--docs docs]
       python -m nsbench.analysis power --protocol P.yaml --pilot A.parquet ... | study --protocol P.yaml [--look K]

Draws from existing results only (make figN runs the missing sweep points first): the run
folders under --root, or a results bundle (--from: nsbench.results.bundle), which gives the same figures
and report. --variant picks the runs of one variant (a sweep folder may hold both); --final picks
the definition of final performance (authors: their box plots' value).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from pathlib import Path

from nsbench.analysis import data, equal_tuning, outputs
from nsbench.core.atomic import atomic_write_text
from nsbench.results import bundle, packing, unpacking
from nsbench.results.run_folder import DamagedRun

FIGURES = ["fig1", "fig2", "fig3", "fig4", "fig5", "fig_aggregate", "validate", "fig_maze", "fig_conjectures",
           "fig_tuning"]
BUNDLE_COMMANDS = ("pack", "merge", "unpack", "publish")
STUDY_COMMANDS = ("power", "study")
PUBLISHED_BUNDLE = "docs/results/quick.parquet"


def bundle_main(argv) -> None:
    ap = argparse.ArgumentParser(prog="python -m nsbench.analysis")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pack", help="every complete run under the folders (and bundles) into one bundle")
    p.add_argument("sources", nargs="+", help="results roots (e.g. results) or bundles to add")
    p.add_argument("-o", "--out", required=True, help="the bundle (*.parquet); an existing one is added to")
    p.add_argument("--fresh", action="store_true", help="replace an existing bundle instead of adding to it")
    p.add_argument("--replace", action="store_true",
                   help="a run of the sources takes the place of the bundle's run in its folder (a re-run: same "
                        "config and seed, say under other kernels); the bundle's other runs and records are kept")
    p.add_argument("--include", action="append", default=[],
                   help="only run folders matching this glob, relative to the root or bundle (repeatable), e.g. "
                        "'sweeps/*/quick/*'; the bundle added to is kept whole")
    m = sub.add_parser("merge", help="several bundles into one")
    m.add_argument("bundles", nargs="+")
    m.add_argument("-o", "--out", required=True)
    u = sub.add_parser("unpack", help="a bundle's runs as run folders (a relaunched sweep then skips them)")
    u.add_argument("bundle")
    u.add_argument("-o", "--out", default="results", help="results root to write into (default: results)")
    u.add_argument("--leave-out-recorded", metavar="KERNELS", default=None,
                   help="runs whose recorded kernels contain this (e.g. unknown, AVX512) are not written, so a "
                        "relaunched sweep computes them again here")
    pub = sub.add_parser("publish", help="docs/'s figures and report regenerated from the published bundle")
    pub.add_argument("--from", dest="bundle", default=PUBLISHED_BUNDLE)
    pub.add_argument("--docs", default="docs")
    pub.add_argument("--budget", default="quick")
    args = ap.parse_args(argv)
    if args.command == "publish":
        from nsbench.analysis import publish

        if not Path(args.bundle).exists():
            outputs.error(f"--from {args.bundle}: no such file")
        try:
            bundle.metadata(args.bundle)  # a plain Parquet file or a damaged one: one line, nothing written
            done = publish.publish(Path(args.bundle), Path(args.docs), args.budget)
        except bundle.BundleError as exc:
            outputs.error(str(exc))
        for figure, what in done.items():
            print(f"publish: {figure}: {what}")
        return
    out = getattr(args, "out", None)
    if args.command in ("pack", "merge") and not bundle.is_bundle(out):
        outputs.error(f"-o {out}: a bundle's name ends in {bundle.SUFFIX}")
    try:
        if args.command == "pack":
            if args.replace and args.fresh:
                outputs.error("--replace and --fresh: --replace swaps runs inside an existing bundle, --fresh starts "
                              "a new one; give one")
            path = packing.pack(args.sources, out, onto=not args.fresh, include=args.include, replace=args.replace)
        elif args.command == "merge":
            path = packing.merge(args.bundles, out)
        else:
            n = unpacking.unpack(args.bundle, out, leave_out=args.leave_out_recorded)
            left = f" (runs recorded as {args.leave_out_recorded!r} left out)" if args.leave_out_recorded else ""
            print(f"unpack: {n} run folders written under {out}{left}")
            return
    except (bundle.BundleError, ValueError) as exc:
        outputs.error(str(exc))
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
        outputs.error(f"--from {args.bundle}: a results bundle's name ends in {bundle.SUFFIX}")
    if args.bundle and not Path(args.bundle).exists():
        outputs.error(f"--from {args.bundle}: no such file")
    root = Path(args.root)
    source = data.Results(root, args.bundle, strict=args.strict)
    out = Path(args.out) if args.out else root / "figures"
    try:
        if args.what in FIGURES:
            mod = importlib.import_module(f"nsbench.analysis.{args.what}")
            behaviors = args.what == "fig_maze"
            if args.results:
                metrics = data.tables.load(*args.results, behaviors=behaviors, strict=args.strict)
                where = ", ".join(args.results)
            else:
                metrics, where = outputs.load_metrics(source, mod.SWEEPS, args.budget, behaviors), source.where()
            outputs.draw(args.what, metrics, out, args.variant, args.final, where, equal_tuning.studies(source, args.budget)
                 if getattr(mod, "WANTS_STUDIES", False) else None)
            return
        text = outputs.write_report(source, args.budget, args.variant, args.final)
    except (bundle.BundleError, DamagedRun) as exc:
        outputs.error(str(exc))
    path = root / ("REPORT.md" if args.variant == "paper" else f"REPORT_{args.variant}.md")
    try:
        root.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)  # a full disk leaves the old report whole, never half of the new one
    except OSError as exc:
        outputs.error(f"{path}: the report could not be written ({exc.strerror or exc}); the old one, if any, is unchanged")
    print(f"report: {path}")


if __name__ == "__main__":
    sys.exit(main())
