"""Ctrl-C (SIGINT) and SIGTERM (what `kill` and SLURM send before a kill) stop a run cleanly:
the generation in progress is finished, a checkpoint is written, run.json says `interrupted`,
and the same command resumes it. A second Ctrl-C stops at once (the last checkpoint stands).

Under submitit on SLURM, USR2 (sent before the time limit, or to preempt) stops the run the same
way, and then goes on to submitit's own handler, which requeues the job: the requeued job resumes
the run. Without this, submitit's handler raised SystemExit in the middle of a generation."""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
from pathlib import Path

log = logging.getLogger("nsbench")
SIGNALS = (signal.SIGINT, signal.SIGTERM)
REQUEUE = (signal.SIGUSR2,)  # owned only where a handler of its own is set (submitit's, on SLURM)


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
            requeue = [s for s in REQUEUE if callable(signal.getsignal(s))]
            self.saved = {s: signal.signal(s, self._asked) for s in (*SIGNALS, *requeue)}
        return self

    def __exit__(self, *exc):
        for s, handler in self.saved.items():
            signal.signal(s, handler)

    def _asked(self, signum, frame):
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt  # the second Ctrl-C: now
        if self.signum is not None:
            return  # asked again (a sweep's launcher repeats SIGTERM until its workers are gone)
        self.signum = signum
        log.warning(f"{self.label}{signal.Signals(signum).name}: stopping after the generation in progress "
                    "(Ctrl-C again to stop at once)")

    def on_generation(self, record) -> None:
        if self.signum is not None:
            self.checkpoint()
            raise Interrupted(self.signum, record.generation)


def pass_on(signum: int) -> None:
    """After a run stopped on `signum`: the handler that owned the signal before the run (submitit's
    USR2 handler requeues the job, then exits), where there is one."""
    handler = signal.getsignal(signum)
    if signum in REQUEUE and callable(handler):
        handler(signum, None)


def forward_to_workers() -> None:
    """In a launching process whose launcher runs each job in a worker process of its own on this
    machine (launcher=local: joblib's loky workers; submitit_local), SIGTERM (`kill <pid>`) is passed
    on to those workers, each of which stops as above; the launcher exits 143 once they are gone.
    Without it, `kill` of the launcher left the workers running and said nothing."""
    if threading.current_thread() is not threading.main_thread():
        return

    def forward(signum, frame):
        workers = child_pids(os.getpid())
        log.warning(f"{signal.Signals(signum).name}: passed on to the sweep's {len(workers)} worker processes; each "
                    "stops after the generation in progress with its checkpoint written; the same command resumes")
        # again every second: a worker in a run asked once stops after its generation (repeats change
        # nothing), and one back in the pool (or that never began a run) ends on it
        while workers := [pid for pid in workers if _running(pid)]:
            for pid in workers:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signum)
            time.sleep(1.0)
        logging.shutdown()
        os._exit(128 + signum)  # Hydra's launcher would turn the workers' exits into tracebacks

    signal.signal(signal.SIGTERM, forward)


def child_pids(parent: int) -> list[int]:
    """The worker processes whose parent is `parent` (Linux's /proc; none elsewhere), without the
    resource trackers multiprocessing starts beside them (they ignore SIGTERM and end with the parent)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == parent and \
                    b"resource_tracker" not in (stat.parent / "cmdline").read_bytes():
                found.append(int(stat.parent.name))
    return found


def _running(pid: int) -> bool:
    try:
        done, _ = os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:  # reaped already (by the launcher's own pool)
        return False
    return done == 0
