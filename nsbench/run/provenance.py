"""What made a run, for its run.json: the package versions, the git commit of the checkout the code
ran from, and whether that checkout had uncommitted changes (the audit trail of a confirmatory
study reads both: analysis/audit.py)."""

from __future__ import annotations

import os
import platform
import subprocess
import time
from importlib import metadata
from pathlib import Path

PACKAGES = ("nsbench", "numpy", "torch", "mujoco", "gymnasium", "hydra-core", "pandas", "rerun-sdk")


def versions(packages=PACKAGES) -> dict:
    """Python's and each package's installed version (None where it is not installed)."""
    out = {"python": platform.python_version()}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def process_started() -> float | None:
    """When this process started (epoch seconds, Linux's /proc: to 1/100 s), None where unknown:
    a run's start-up is the time from here to its first generation."""
    try:
        boot = next(float(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
        ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        return boot + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, StopIteration, IndexError, ValueError):
        return None


_job_began: list[float | None] = []  # when the job now running began (launch/cli.py marks it)


def mark_job_start() -> None:
    """A job begins: for a process's first job at the process's start (imports and Hydra included),
    for each later one (a sweep's next point in the same process) now."""
    _job_began[:] = [process_started() if not _job_began else time.time()]


def startup_seconds() -> float | None:
    """Seconds from the job's start to now, None where no job was marked or its start is unknown (a
    fleet's runs, which share one process, or code that calls the runner itself)."""
    began = _job_began[0] if _job_began else None
    return None if began is None else max(0.0, time.time() - began)


def git_commit() -> str | None:
    """The commit of the checkout nsbench runs from (None outside git)."""
    try:
        here = Path(__file__).resolve().parent
        res = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        return res.stdout.strip() if res.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def git_dirty() -> bool | None:
    """Whether the checkout's tracked files differ from its commit (a run's code is then not git_commit's)."""
    try:
        here = Path(__file__).resolve().parent
        res = subprocess.run(["git", "-C", str(here), "diff", "--quiet", "HEAD", "--"], capture_output=True, timeout=5)
        return {0: False, 1: True}.get(res.returncode)
    except (OSError, subprocess.SubprocessError):
        return None


def piece(began: float, from_generation: int = 0) -> dict:
    """What one stretch of a run's computation was made from: a resumed run has one per piece."""
    return {"git_commit": git_commit(), "git_dirty": git_dirty(), "host": platform.node(), "began": began,
            "from_generation": from_generation}
