"""`python -m nsbench.launch.replay BUNDLE`: rerun the first generations of each run a bundle publishes,
under this process's kernels (nsbench/core/kernels.py), and compare them row by row with the bundle.

Which published numbers can a reader reproduce on this machine, and which were computed on other
kernels (an AVX-512 CPU, or before run.json recorded them)? A run whose first generations differ
here was computed with other kernels, and its later numbers will not be reproduced either. One
whose first generations agree is evidence, not proof: kernels that differ only in a rarely used
path (MKL's branch moves the AE's novelty from generation 7 of the default run) agree for a while;
`--generations 0` replays each run whole. The table goes to stdout and, with --out, to a CSV.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from nsbench.config import complete
from nsbench.core import kernels
from nsbench.core.metrics import COLUMNS, TIMING
from nsbench.results.run_folder import METRICS_FILE


def _replay_config(cfg: dict, generations: int) -> dict:
    """The run's config, shortened to `generations`, with nothing written but metrics.csv."""
    cfg = complete(cfg)
    return {**cfg, "generations": generations, "quiet": True, "plot": False, "checkpoint_every": 0,
            "save_behaviors": False, "tracker": None, "workers": "auto", "kernels": kernels.policy(),
            "rerun": {**(cfg.get("rerun") or {}), "mode": "off"}}


def _first_difference(old: pd.DataFrame, new: pd.DataFrame) -> tuple[int | None, list[str]]:
    cols = [c for c in COLUMNS if c not in TIMING and c in old and c in new]
    for g in range(min(len(old), len(new))):
        a, b = old[cols].iloc[g].to_numpy(np.float64), new[cols].iloc[g].to_numpy(np.float64)
        if not np.array_equal(a, b, equal_nan=True):
            return g, [c for c, x, y in zip(cols, a, b) if not (x == y or (np.isnan(x) and np.isnan(y)))]
    return None, []


def replay(bundle, generations: int = 3, include=(), limit: int | None = None, log=print,
           recorded: str | None = None) -> pd.DataFrame:
    """One row per replayed run: the kernels it recorded, and whether its first generations agree here."""
    from nsbench.results.bundle import read_table
    from nsbench.results.identity import kernels_text
    from nsbench.run.runner import run

    df, _ = read_table(bundle)
    rows = []
    for run_dir, g in df.groupby("run_dir", sort=True):
        if include and not any(fnmatch.fnmatch(run_dir, pattern) for pattern in include):
            continue
        if recorded is not None and recorded not in kernels_text(g):
            continue
        if limit is not None and len(rows) >= limit:
            break
        g = g.sort_values("generation")
        n = len(g) if generations == 0 else min(generations, len(g))
        with tempfile.TemporaryDirectory() as tmp:
            run(_replay_config(json.loads(g["config_json"].iloc[0]), n), Path(tmp))
            new = pd.read_csv(Path(tmp) / METRICS_FILE)
        first, columns = _first_difference(g.head(n).reset_index(drop=True), new)
        rows.append({"run_dir": run_dir, "recorded_kernels": kernels_text(g), "generations": n,
                     "agrees": first is None, "first_difference": first, "columns": " ".join(columns)})
        log(f"{'agrees' if first is None else f'differs at generation {first} ({columns[0]})':<40} {run_dir}")
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m nsbench.launch.replay", description=__doc__.split("\n\n")[0])
    ap.add_argument("bundle", help="a results bundle, e.g. docs/results/quick.parquet")
    ap.add_argument("--generations", type=int, default=3, help="generations replayed per run (default 3; 0: the whole run)")
    ap.add_argument("--include", action="append", default=[], metavar="GLOB",
                    help="only run folders matching GLOB (repeatable), e.g. 'sweeps/methods/*'")
    ap.add_argument("--recorded", metavar="TEXT", help="only runs whose recorded kernels contain TEXT, e.g. "
                    "AVX512, or unknown (made before run.json recorded them)")
    ap.add_argument("--limit", type=int, help="at most this many runs")
    ap.add_argument("--out", help="write the table to this CSV")
    args = ap.parse_args(argv)
    if args.generations < 0:
        ap.error(f"--generations={args.generations}: must be >= 0 (0: the whole run)")
    if not Path(args.bundle).is_file():
        ap.error(f"{args.bundle}: no such bundle")
    print(f"# replaying under kernels={kernels.policy()} ({kernels.kernels()['cpu']}), {args.generations} "
          "generations per run", flush=True)
    table = replay(args.bundle, args.generations, args.include, args.limit, log=lambda s: print(s, flush=True),
                   recorded=args.recorded)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.out, index=False)
    if len(table):
        summary = table.groupby("recorded_kernels")["agrees"].agg(["sum", "count"])
        for k, r in summary.iterrows():
            print(f"# recorded kernels {k}: {int(r['sum'])} of {int(r['count'])} agree here")
    return 0


if __name__ == "__main__":
    sys.exit(main())
