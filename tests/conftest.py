"""Loaded by pytest before any test module: nsbench first, so its kernel policy (nsbench/core/kernels.py)
is set before numpy and torch load, and runs made inside the test process are pinned as a user's are."""

import os

import pytest

import nsbench  # noqa: F401

# Ray starts its task workers at nice 15 (its RAY_worker_niceness default, for the raylet's sake). In
# the suite's session they compete with the other test workers at nice 0 and get a few percent of a
# core: the killed-Ray-worker test took 567 s beside two busy loops, 77 s at 0; in the suite 277 s, now 57 s.
os.environ.setdefault("RAY_worker_niceness", "0")


@pytest.hookimpl(optionalhook=True)  # pytest without xdist (scripts/gpu_check.sh's parity step) has no such hook
def pytest_xdist_auto_num_workers(config):
    """`-n auto`: one worker more than the cores this process may use. A fifth of the suite's time the
    workers wait on processes of their own (a SLURM or Ray cluster starting, a job being requeued, a
    launcher's jobs), and with one worker per core those cores sat idle (158% CPU of 200%)."""
    return len(os.sched_getaffinity(0)) + 1
