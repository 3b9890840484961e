"""After a multirun: one table listing every grid point of the sweep and its state.

A Hydra callback (conf/config.yaml, hydra.callbacks) that expands the sweep's grid with Hydra's
own basic-sweeper logic, finds each point's run folder by the same override_dirname Hydra gave
it, and writes <sweep dir>/summary.csv (and .parquet): complete, failed (with the error),
incomplete (started, not finished) or missing (never started).
"""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd
from hydra._internal.config_loader_impl import get_overrides_dirname
from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from nsbench import results

log = logging.getLogger("nsbench")


def grid_points(config: DictConfig) -> list[list[str]]:
    params = [f"{k}={v}" for k, v in (config.hydra.sweeper.get("params") or {}).items()]
    parser = OverridesParser.create()
    overrides = parser.parse_overrides(params + list(config.hydra.overrides.task))
    return BasicSweeper.split_arguments(overrides, None)[0]


def summarize(config: DictConfig) -> pd.DataFrame:
    sweep_dir = Path(config.hydra.sweep.dir)
    od = config.hydra.job.config.override_dirname
    parser = OverridesParser.create()
    rows = []
    for job in grid_points(config):
        name = get_overrides_dirname(parser.parse_overrides(job), list(od.exclude_keys), od.item_sep, od.kv_sep)
        run_dir = sweep_dir / name
        try:
            info = results.read_run_json(run_dir)
        except ValueError as exc:
            info = {"status": "failed", "error": str(exc)}
        status = "missing" if info is None else {"running": "incomplete"}.get(info["status"], info["status"])
        rows.append({"grid_point": name, "status": status, "run_dir": str(run_dir),
                     "final_performance": (info or {}).get("final_performance"),
                     "error": (info or {}).get("error")})
    return pd.DataFrame(rows)


class SweepSummary(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        df = summarize(config)
        out = Path(config.hydra.sweep.dir)
        out.mkdir(parents=True, exist_ok=True)
        df.to_csv(out / "summary.csv", index=False)
        try:
            df.to_parquet(out / "summary.parquet", index=False)
        except ImportError:  # pyarrow is a core dependency; keep the CSV if it is missing
            pass
        counts = ", ".join(f"{n} {s}" for s, n in df["status"].value_counts().items())
        log.info(f"sweep summary: {len(df)} grid points ({counts}): {out / 'summary.csv'}")
