"""Which packed copies are one run: a run is (config_hash, seed, kernels); copies of one identity must
agree, one run folder holds one run, and a re-run takes its run's place only under its config and seed.
packing.py applies these rules to what it gathers.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from nsbench.core.kernels import ARITHMETIC, TORCH_KEYS
from nsbench.core.metrics import COLUMNS, TIMING
from nsbench.novelty import TORCH_KINDS
from nsbench.results.bundle import BundleError

KERNEL_KEYS = ARITHMETIC  # what decides the arithmetic (nsbench/core/kernels.py)


def kernels_text(rows: pd.DataFrame) -> str:
    """The run's CPU kernels as one text ("unknown" for runs made before run.json recorded them);
    keys a run did not record yet are left out, so older runs keep the identity they were packed with.
    torch's keys count only for a run that trains a torch model: an ES or kNN run has recorded none
    since 2026-12-25 (it never imports torch), and one recorded before is the same run."""
    kind = rows["cfg.novelty.kind"].iloc[0] if "cfg.novelty.kind" in rows else None
    keys = [k for k in KERNEL_KEYS if kind in TORCH_KINDS or k not in TORCH_KEYS]
    values = [rows[f"run.kernels.{k}"].iloc[0] if f"run.kernels.{k}" in rows else None for k in keys]
    known = [str(v) for v in values if not (v is None or (isinstance(v, float) and np.isnan(v)))]
    return " | ".join(known) if known else "unknown"


def _identity(rows: pd.DataFrame) -> tuple:
    """(config_hash, seed, kernels): one config and seed computed on other CPU kernels is another
    result, as legitimate as the first (nsbench/core/kernels.py), so both are kept."""
    return rows["config_hash"].iloc[0], int(rows["cfg.seed"].iloc[0]), kernels_text(rows)


def _same_result(a: pd.DataFrame, b: pd.DataFrame) -> bool:
    cols = [c for c in COLUMNS if c not in TIMING]
    if len(a) != len(b):
        return False
    x, y = a[cols].to_numpy(dtype=np.float64), b[cols].to_numpy(dtype=np.float64)
    return bool(np.array_equal(x, y, equal_nan=True))


def deduplicate(runs: list[tuple[str, pd.DataFrame]]) -> list[pd.DataFrame]:
    """One frame per run folder. `runs`: (source, frame) pairs. A run is identified by
    (config_hash, seed, kernels): every copy of one identity must hold the same result (else an
    error naming both), and copies in one run folder are kept once, the first by run.started whatever
    order the sources came in. Copies in different folders (one configuration that two sweeps
    share: Fig 5's seq_length L=50 is archive_size 1000) are all kept, so each sweep keeps its grid."""
    first_of: dict[tuple, tuple[str, pd.DataFrame]] = {}
    by_folder: dict[tuple, pd.DataFrame] = {}
    for source, rows in sorted(runs, key=lambda r: (r[1]["run_dir"].iloc[0], str(r[1]["run.started"].iloc[0]), r[0])):
        key = _identity(rows)
        if key in first_of:
            kept_source, kept = first_of[key]
            if not _same_result(kept, rows):
                raise BundleError(
                    f"two different results for run config_hash={key[0]} seed={key[1]} on the same kernels "
                    f"({key[2]}): {kept_source}:{kept['run_dir'].iloc[0]} and {source}:{rows['run_dir'].iloc[0]}")
        else:
            first_of[key] = (source, rows)
        folder = rows["run_dir"].iloc[0]
        other = next((k for k in by_folder if k[-1] == folder and k[:-1] != key), None)
        if other is not None:  # one grid point, two computations (a config changed, or another machine's run)
            what = (f"config_hash={other[0]} seed={other[1]} and config_hash={key[0]} seed={key[1]}"
                    if other[:2] != key[:2] else f"one run on two CPUs' kernels ({other[2]}; {key[2]})")
            raise BundleError(f"{folder} holds two different runs: {what} ({source}); pack one of them")
        by_folder.setdefault((*key, folder), rows)
    return [rows for _, rows in sorted(by_folder.items(), key=lambda kv: kv[0][-1])]


def replaced(kept: list, new: list) -> list:
    """The bundle's runs (`kept`) less those a re-run in `new` takes the place of: one run folder,
    the same config and seed (other kernels, say); a folder re-run under another config is refused."""
    by_folder = {rows["run_dir"].iloc[0]: _identity(rows)[:2] for _, rows in new}
    missing = sorted(set(by_folder) - {rows["run_dir"].iloc[0] for _, rows in kept})
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise BundleError(f"--replace: {missing[0]}{more} is not in the bundle: --replace only swaps runs it holds; "
                          "pack new runs without it")
    out = []
    for source, rows in kept:
        folder = rows["run_dir"].iloc[0]
        if folder not in by_folder:
            out.append((source, rows))
        elif _identity(rows)[:2] != by_folder[folder]:
            (h, seed), (h2, seed2) = _identity(rows)[:2], by_folder[folder]
            raise BundleError(f"--replace: {folder} is config_hash={h} seed={seed} in {source} and config_hash={h2} "
                              f"seed={seed2} in the re-run: a re-run has its run's config and seed")
        else:
            warnings.warn(f"replaced by its re-run: {folder} ({kernels_text(rows)})", stacklevel=3)
    return out
