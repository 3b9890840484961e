"""TensorBoard: event files in the run folder (tracker.tensorboard.dir, default tb/), one scalar
per metric at step = generation; `tensorboard --logdir results` shows every run of every sweep."""

from __future__ import annotations

import math


def open_sink(opts: dict, info):
    return TensorBoardSink(info.run_dir / opts["dir"], info)


class TensorBoardSink:
    def __init__(self, folder, info):
        from torch.utils.tensorboard import SummaryWriter  # needs the tensorboard package

        # A resumed run re-runs the generations after its checkpoint: purge_step hides the events
        # an earlier process wrote at or after it, so TensorBoard reads one value per step.
        earlier = folder.exists() and any(folder.iterdir())
        self.writer = SummaryWriter(str(folder), purge_step=info.start if earlier else None)
        self.logged_through = info.start - 1
        if not earlier:
            self.writer.add_text("config_hash", info.config_hash, 0)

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
