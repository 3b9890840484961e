"""Weights & Biases, offline by default (no account, no network): the run's files go to the run
folder's wandb/, group = the sweep, the resolved config as wandb.config; `wandb sync
results/sweeps/<sweep>/<budget>/*/wandb/offline-run-*` uploads them later."""

from __future__ import annotations

import math
import os
import secrets
import time

from nsbench.results.run_folder import sweep_group
from nsbench.run.trackers import wandb_files
from nsbench.run.trackers.folders import set_aside

_SERVICE_OURS = False  # whether this process started the W&B service it talks to
RELEASED_WITHIN_S = 60.0  # a resume after a kill waits this long at most for the old W&B service to let go
WRITTEN_WITHIN_S = 10.0  # finish() waits this long at most for the W&B service to write the run's end


def open_sink(opts: dict, info):
    return WandBSink(opts, info)


class WandBSink:
    def __init__(self, opts: dict, info):
        import wandb

        self.folder = info.run_dir / "wandb"
        if info.superseded:  # another config's runs: kept apart, so `wandb sync .../wandb/offline-run-*` sends this one
            set_aside(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        saved = info.saved or {}
        self.run_id = saved.get("run_id") or secrets.token_hex(4)
        steps = [row["_step"] for row in wandb_files.history(self.folder, self.run_id) if "_step" in row]
        self.logged_through = max(steps, default=-1)
        os.environ.setdefault("WANDB_SILENT", "true")
        global _SERVICE_OURS
        if not _SERVICE_OURS:  # a service inherited from the process that started us (a test, a notebook)
            os.environ.pop("WANDB_SERVICE", None)  # may hold this very run from a killed process: start our own
            _SERVICE_OURS = True
        config = {k: v for k, v in info.config.items() if k != "hydra"}
        kwargs = dict(mode=opts["mode"], project=opts["project"], entity=opts.get("entity"),
                      group=opts.get("group") or sweep_group(info.run_dir), name=info.name, id=self.run_id,
                      resume="allow", reinit="create_new", dir=str(info.run_dir), config=config,
                      tags=[f"{k}={v}" for k, v in info.tags.items()], settings=wandb.Settings(silent=True, console="off"))
        deadline = time.monotonic() + RELEASED_WITHIN_S
        while True:
            try:
                self.run = wandb.init(**kwargs)
                break
            except Exception as exc:  # a killed process's W&B service holds the run id until it sees its parent gone
                if "in use" not in str(exc) or time.monotonic() > deadline:
                    raise
                time.sleep(1.0)

    def state(self) -> dict:
        return {"run_id": self.run_id}

    def log(self, step: int, values: dict) -> None:
        self.run.log({k: math.nan if v is None else v for k, v in values.items()}, step=step)
        self.logged_through = step

    def finish(self, status: str, artifacts) -> None:
        ended_before = len(wandb_files.exit_codes(self.folder, self.run_id))
        self.run.summary["status"] = status
        self.run.finish(exit_code=0 if status == "complete" else 1)
        # the service writes the run's last records a moment after finish() returns: wait for its
        # end record, so a resume or a reader right after sees every step
        deadline = time.monotonic() + WRITTEN_WITHIN_S
        while len(wandb_files.exit_codes(self.folder, self.run_id)) <= ended_before and time.monotonic() < deadline:
            time.sleep(0.05)
