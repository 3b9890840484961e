"""Weights & Biases, offline by default (no account, no network): the run's files go to the run
folder's wandb/, group = the sweep, the resolved config as wandb.config; `wandb sync
results/sweeps/<sweep>/<budget>/*/wandb/offline-run-*` uploads them later."""

from __future__ import annotations

import math
import os
import secrets

from nsbench.run_paths import sweep_group
from nsbench.trackers import wandb_files


def open_sink(opts: dict, info):
    return WandBSink(opts, info)


class WandBSink:
    def __init__(self, opts: dict, info):
        import wandb

        self.folder = info.run_dir / "wandb"
        self.folder.mkdir(parents=True, exist_ok=True)
        saved = info.saved or {}
        self.run_id = saved.get("run_id") or secrets.token_hex(4)
        steps = [row["_step"] for row in wandb_files.history(self.folder, self.run_id) if "_step" in row]
        self.logged_through = max(steps, default=-1)
        os.environ.setdefault("WANDB_SILENT", "true")
        config = {k: v for k, v in info.config.items() if k != "hydra"}
        self.run = wandb.init(mode=opts["mode"], project=opts["project"], entity=opts.get("entity"),
                              group=opts.get("group") or sweep_group(info.run_dir), name=info.name,
                              id=self.run_id, resume="allow", dir=str(info.run_dir), config=config,
                              tags=[f"{k}={v}" for k, v in info.tags.items()],
                              settings=wandb.Settings(silent=True, console="off"))

    def state(self) -> dict:
        return {"run_id": self.run_id}

    def log(self, step: int, values: dict) -> None:
        self.run.log({k: math.nan if v is None else v for k, v in values.items()}, step=step)
        self.logged_through = step

    def finish(self, status: str, artifacts) -> None:
        self.run.summary["status"] = status
        self.run.finish(exit_code=0 if status == "complete" else 1)
