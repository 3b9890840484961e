"""What made a run, for its run.json: the package versions, the git commit of the checkout the code
ran from, and whether that checkout had uncommitted changes (the audit trail of a confirmatory
study reads both: analysis/audit.py)."""

from __future__ import annotations

import platform
import subprocess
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
