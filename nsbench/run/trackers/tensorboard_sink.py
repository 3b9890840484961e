"""TensorBoard: event files in the run folder (tracker.tensorboard.dir, default tb/), one scalar
per metric at step = generation; `tensorboard --logdir results` shows every run of every sweep."""

from __future__ import annotations

import math

from nsbench.run.trackers.folders import set_aside


def open_sink(opts: dict, info):
    return TensorBoardSink(info.run_dir / opts["dir"], info)


class TensorBoardSink:
    def __init__(self, folder, info):
        from torch.utils.tensorboard import SummaryWriter  # needs the tensorboard package

        if info.superseded:
            set_aside(folder)
        earlier = folder.exists() and any(folder.iterdir())
        # Resumed: the generations after the checkpoint run again. purge_step hides the events an
        # earlier process wrote from there on, so TensorBoard reads one value per step; those
        # before it are taken as there (a folder without events gets the whole history).
        self.writer = SummaryWriter(str(folder), purge_step=info.start if earlier else None)
        self.logged_through = info.start - 1 if earlier else -1
        self.writer.add_text("config_hash", info.config_hash, max(info.start, 0))

    def state(self) -> dict:
        return {}

    def log(self, step: int, values: dict) -> None:
        for name, value in values.items():
            self.writer.add_scalar(name, math.nan if value is None else float(value), step)
        self.writer.flush()
        self.logged_through = step

    def finish(self, status: str, artifacts) -> None:
        self.writer.add_text("status", status, max(self.logged_through, 0))
        self.writer.close()
