"""The figures and the report as files, drawn from a results source (analysis/data.py Results):
what the command line (analysis/__main__.py) and `publish` (analysis/publish.py) both write."""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path

import matplotlib.pyplot as plt

from nsbench.analysis import (
    bias,
    conjectures,
    data,
    equal_tuning,
    fig_aggregate,
    novelty_cost,
    pressure,
    protocol,
    report,
    robustness,
    walker2d,
)
from nsbench.results import bundle


def error(message: str):
    raise SystemExit(f"analysis: error: {message}")


def load_metrics(source: data.Results, sweeps, budget: str, behaviors: bool = False) -> "data.pd.DataFrame":
    missing = [source.folder(s, budget) for s in sweeps if not source.has(s, budget)]
    if missing:
        error(f"no results at {', '.join(missing)} in {source.where()}"
               + ("" if source.bundle else " (run the sweep first, e.g. make fig1)"))
    frames = [source.runs(s, budget, behaviors=behaviors) for s in sweeps]
    frames = [f for f in frames if len(f)]
    return data.pd.concat(frames, ignore_index=True) if frames else data.pd.DataFrame()


def draw(name: str, metrics, out: Path, variant: str = "paper", final: str = "paper", where: str = "",
         studies: dict | None = None, formats: tuple[str, ...] = ("png", "pdf")) -> Path:
    """studies: the tuning studies, for a figure that draws them (fig_tuning). formats: the image files
    written beside the table (publish keeps the PNG only: a PDF is a third of the drawing's time)."""
    mod = importlib.import_module(f"nsbench.analysis.{name}")
    options = {"final": final} if "final" in inspect.signature(mod.make).parameters else {}
    if getattr(mod, "WANTS_STUDIES", False):
        options["studies"] = studies
    if name != "validate":  # the validation figure shows both variants side by side
        metrics = metrics[data.variant_of(metrics) == variant] if len(metrics) else metrics
    if metrics.empty:
        error(f"no complete {variant} runs in {where}")
    fig, table = mod.make(metrics, reference=getattr(mod, "reference", data.reference_curves)(), **options)
    out.mkdir(parents=True, exist_ok=True)
    stem = name if variant == "paper" else f"{name}_{variant}"
    for ext in formats:
        fig.savefig(out / f"{stem}.{ext}", dpi=120)
    plt.close(fig)
    table.to_csv(out / f"{stem}.csv", index=False)
    also = ", ".join(f".{ext}" for ext in [*formats[1:], "csv"])
    print(f"{name}: {out / (stem + '.' + formats[0])} (+ {also}; {metrics['run_dir'].nunique()} runs)")
    return out / f"{stem}.{formats[0]}"


def write_report(source: data.Results, budget: str, variant: str, final: str) -> str:
    from nsbench.config.compose import budget_sweeps
    from nsbench.config.sweep_grid import PAPER_SWEEPS  # claims 1-5; a budget defines all or some (budget.sweeps)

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
    grid = bias.grid_selection(parts["sparsity"], final) if len(parts["sparsity"]) else None
    aggregate = fig_aggregate.tables(parts["methods"], final) if len(parts["methods"]) else None
    text = report.render(budget, tables, agg, novelty_cost.read(source.bench("novelty"), where), where, final,
                         variant, bias=bias.selection_bias(data.reference_configurations()), grid=grid,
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
            "(nsbench/results/integrity.py), so no number above uses them and their sweeps count as partial in the coverage "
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
