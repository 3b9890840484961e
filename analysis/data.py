"""Loading: our runs (via nsbench.results) and the authors' published runs (reference/)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from nsbench.core.final import final_performance
from nsbench.results import bundle, integrity, packing, tables

REFERENCE = Path(__file__).resolve().parent / "reference"
TASK_ORDER = ["inverted_pendulum", "inverted_double_pendulum", "half_cheetah", "hopper"]  # the paper's four
TASK_LABEL = {"inverted_pendulum": "InvertedPendulum", "inverted_double_pendulum": "InvertedDoublePendulum",
              "half_cheetah": "HalfCheetah", "hopper": "Hopper", "walker2d": "Walker2d"}
PAPER_METHODS = ("es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae")
METHOD_LABEL = {"es": "ES", "ns_knn": "NS-KNN", "ns_ae": "NS-AE", "nsr_knn": "NSR-KNN", "nsr_ae": "NSR-AE"}
METHOD_COLOR = {"es": "tab:gray", "ns_knn": "tab:blue", "ns_ae": "tab:orange", "nsr_knn": "tab:green",
                "nsr_ae": "tab:red"}
# the paper's conjecture (Sec. VI), beyond its five methods: figures and tables name it, claims never pool it
METHOD_LABEL.update(ns_seq_ae="NS-SEQ-AE", nsr_seq_ae="NSR-SEQ-AE")
METHOD_COLOR.update(ns_seq_ae="tab:purple", nsr_seq_ae="tab:brown")


def load_runs(*paths, per="run") -> pd.DataFrame:
    """Complete runs only; incomplete ones are skipped with a warning naming them."""
    return tables.load(*paths, per=per)


def reference_curves() -> pd.DataFrame:
    """The authors' learning curves (best configuration per task and method), gym v2."""
    return pd.read_csv(REFERENCE / "curves.csv.gz")


def reference_configurations() -> pd.DataFrame:
    """Per task and method of the authors' main runs: configurations run, best and median final mean."""
    return pd.read_csv(REFERENCE / "configurations.csv")


def validation_reference() -> pd.DataFrame:
    """The authors' runs of the configurations nsbench's defaults match (fig-validate)."""
    return pd.read_csv(REFERENCE / "validation.csv.gz")


def variant_of(metrics: pd.DataFrame) -> pd.Series:
    """Each row's variant: variant.name, or paper for runs made before variants existed."""
    if "variant.name" not in metrics:
        return pd.Series("paper", index=metrics.index)
    return metrics["variant.name"].fillna("paper")


def final_per_run(metrics: pd.DataFrame, keys: list[str], final: str = "paper") -> pd.DataFrame:
    """One row per run: the keys and its final performance (final_performance with
    the named definition: "paper", or "authors" for their box plots' value)."""
    rows = []
    for run_dir, g in metrics.groupby("run_dir", sort=True):
        g = g.sort_values("generation")
        row = {k: g[k].iloc[0] for k in keys}
        row.update(run_dir=run_dir, final=final_performance(g["centre_return"].to_numpy(), final))
        rows.append(row)
    return pd.DataFrame(rows)


def tasks_in(df: pd.DataFrame) -> list[str]:
    present = set(df["env.name"]) if len(df) else set()
    return [t for t in TASK_ORDER if t in present] + sorted(present - set(TASK_ORDER))


def task_label(task: str) -> str:
    """A task's name in tables and panels, marked where the paper did not show it."""
    return TASK_LABEL.get(task, task) + ("" if task in TASK_ORDER else " (not in the paper)")


def paper_tasks_in(df: pd.DataFrame) -> list[str]:
    """The paper's tasks among these runs: its claims and aggregates are about them alone (a task
    it did not show, e.g. Walker2d, is judged apart: analysis/walker2d.py)."""
    return [t for t in tasks_in(df) if t in TASK_ORDER]


class Results:
    """Where an analysis reads runs: a results root of run folders (`results/`), or a results
    bundle (`*.parquet`, nsbench.results.bundle) packed from one. Both give the same tidy frames, the
    same recorded sweep grids and the same bench timings, so every figure and report is drawn
    alike from either."""

    def __init__(self, root="results", bundle_path=None, strict: bool = False):
        """strict: a damaged run folder (nsbench.results.integrity) fails the reader instead of being left out."""
        self.root = Path(root)
        self.bundle = Path(bundle_path) if bundle_path else None
        self._rows = None
        self._tidy: dict[tuple, pd.DataFrame] = {}  # a bundle's tidy frames, by (sweep, budget, behaviors)
        self.strict = strict
        self.left_out: dict[str, str] = {}  # run folder -> why it was left out as damaged

    def _bundle_rows(self) -> pd.DataFrame:
        """The bundle's table as stored (read once)."""
        if self._rows is None:
            self._rows = bundle.read_table(self.bundle)[0]
        return self._rows

    @staticmethod
    def folder(sweep: str, budget: str) -> str:
        """A sweep's folder relative to the results root (the name a bundle keeps it under)."""
        return f"sweeps/{sweep}/{budget}"

    def where(self) -> str:
        return str(self.bundle) if self.bundle else str(self.root)

    def has(self, sweep: str, budget: str) -> bool:
        if self.bundle:
            rows = self._bundle_rows()
            return bool(len(rows)) and rows["run_dir"].str.startswith(self.folder(sweep, budget) + "/").any()
        return (self.root / self.folder(sweep, budget)).exists()

    def runs(self, sweep: str, budget: str, behaviors: bool = False) -> pd.DataFrame:
        """Every complete run of a sweep's folder at a budget, one row per generation."""
        if self.bundle:  # a bundle does not change under a reader: each folder tidied once (publish asks ~20 times)
            key = (sweep, budget, behaviors)
            if key not in self._tidy:
                self._tidy[key] = bundle.tidy_rows(self._bundle_rows(), "generation", behaviors,
                                                   under=self.folder(sweep, budget), strict=self.strict,
                                                   left_out=self.left_out)
            return self._tidy[key].copy()
        d = self.root / self.folder(sweep, budget)
        return tables.load(d, per="generation", behaviors=behaviors, strict=self.strict, left_out=self.left_out) \
            if d.exists() else pd.DataFrame()

    def grid(self, sweep: str, budget: str) -> tuple[list[str], list[str]] | None:
        """The grid points every recorded launch of a sweep folder asked for (their union), and
        the launches' overrides; None if it was never launched."""
        if self.bundle:
            g = bundle.metadata(self.bundle)["grids"].get(self.folder(sweep, budget))
        else:
            g = packing.recorded_grid(self.root / self.folder(sweep, budget))
        return (g["points"], g["overrides"]) if g else None

    def complete_points(self, sweep: str, budget: str) -> set[str]:
        folder = self.folder(sweep, budget)
        if self.bundle:
            rows = self._bundle_rows()
            names = rows.loc[rows["run_dir"].str.startswith(folder + "/"), "run_dir"] if len(rows) else []
            return {n[len(folder) + 1:] for n in names if n not in self.left_out}  # left out as damaged: missing
        from nsbench.results.run_folder import count_with_status

        d = self.root / folder
        return {p.name for p in d.iterdir() if p.is_dir() and count_with_status(d, [p.name], ("complete",))
                and not integrity.damage(p)} if d.exists() else set()

    def study_folders(self, budget: str) -> list[str]:
        """The tuning studies' folders at a budget (sweeps/tune/<budget>/<env>/<method>)."""
        under = f"sweeps/tune/{budget}/"
        if self.bundle:
            return sorted(f for f in bundle.metadata(self.bundle).get("studies", {}) if f.startswith(under))
        from nsbench.results.studies import STUDY_FILE

        return sorted(db.parent.relative_to(self.root).as_posix() for db in (self.root / under).glob(f"*/*/{STUDY_FILE}"))

    def study(self, folder: str) -> list[dict] | None:
        """A tuning study's finished trials in order (nsbench.results.studies.study_record), or None."""
        if self.bundle:
            return bundle.metadata(self.bundle).get("studies", {}).get(folder)
        from nsbench.results.studies import STUDY_FILE, study_record

        return study_record(self.root / folder) if (self.root / folder / STUDY_FILE).exists() else None

    def bench(self, name: str) -> str | None:
        """A bench result's text (e.g. the novelty timings of claim 6), or None."""
        if self.bundle:
            return bundle.metadata(self.bundle)["bench"].get(name)
        p = self.root / bundle.BENCH_FILES[name]
        return p.read_text() if p.exists() else None


def _of_variant(point: str, variant: str) -> bool:
    tokens = dict(t.partition("=")[::2] for t in point.split(","))
    return tokens.get("variant", "paper") == variant


def sweep_coverage(source: Results, budget: str, sweeps, variant: str = "paper") -> pd.DataFrame:
    """Per sweep: the grid its launches recorded (so a launch with other seeds or a subset is
    reported as what it was; the config's own grid where it was never launched), how many of
    those points hold a complete result, and so whether a report drawn from it is whole."""
    from nsbench.config.compose import expected_points

    rows = []
    for sweep in sweeps:
        recorded = source.grid(sweep, budget)
        if recorded:
            names, overrides = recorded
            names = [n for n in names if _of_variant(n, variant)]
            launched = "; ".join(overrides) or "(the sweep's defaults)"
        else:
            names = expected_points(sweep, budget, [] if variant == "paper" else [f"variant={variant}"])
            launched = "never launched: the config's grid"
        complete = len(set(names) & source.complete_points(sweep, budget))
        status = "complete" if names and complete == len(names) else "partial" if complete else "not run"
        rows.append({"sweep": sweep, "folder": Results.folder(sweep, budget), "grid_points": len(names),
                     "complete_runs": complete, "status": status, "launched with": launched})
    return pd.DataFrame(rows)


def kernel_coverage(runs_by_sweep: dict) -> pd.DataFrame:
    """Per sweep, how many of the runs a report read were computed under each kernel policy and
    kernel set (nsbench/core/kernels.py): pinned runs reproduce on every x86-64 machine with AVX2 and
    FMA, native ones only where the kernels match."""
    rows = []
    for sweep, runs in runs_by_sweep.items():
        if not len(runs) or "run_kernels" not in runs:
            continue
        per_run = runs.groupby("run_dir")["run_kernels"].first()
        for kernels, n in per_run.value_counts().sort_index().items():
            rows.append({"sweep": sweep, "kernels": kernels, "runs": int(n)})
    return pd.DataFrame(rows)
