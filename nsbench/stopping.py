"""Ctrl-C (SIGINT) and SIGTERM (what `kill` and SLURM send before a kill) stop a run cleanly:
the generation in progress is finished, a checkpoint is written, run.json says `interrupted`,
and the same command resumes it. A second Ctrl-C stops at once (the last checkpoint stands)."""

from __future__ import annotations

import logging
import signal
import threading

log = logging.getLogger("nsbench")
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(Exception):
    """The run stopped on a signal after a whole generation, its state checkpointed."""

    def __init__(self, signum: int, generation: int):
        self.signum, self.generation = signum, generation
        super().__init__(f"{signal.Signals(signum).name} after generation {generation}: checkpoint written; "
                         "the same command resumes the run")


class StopOnSignal:
    """A trainer callback (the last) and a context manager that owns SIGINT and SIGTERM while
    the run runs; `checkpoint()` writes the trainer's state when it stops."""

    def __init__(self, checkpoint, label: str = ""):
        self.checkpoint, self.label, self.signum, self.saved = checkpoint, label, None, {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():  # signals go to the main thread only
            self.saved = {s: signal.signal(s, self._asked) for s in SIGNALS}
        return self

    def __exit__(self, *exc):
        for s, handler in self.saved.items():
            signal.signal(s, handler)

    def _asked(self, signum, frame):
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt  # the second Ctrl-C: now
        self.signum = signum
        log.warning(f"{self.label}{signal.Signals(signum).name}: stopping after the generation in progress "
                    "(Ctrl-C again to stop at once)")

    def on_generation(self, record) -> None:
        if self.signum is not None:
            self.checkpoint()
            raise Interrupted(self.signum, record.generation)
