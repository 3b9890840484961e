"""nsbench: novelty-guided evolution strategies on MuJoCo, as in Ramamurthy et al. (IJCNN 2020)."""

import os as _os

from nsbench import kernels as _kernels

THREAD_VARIABLES = _kernels.THREAD_VARIABLES


def limit_math_threads(force: bool = False) -> None:
    """One BLAS/OpenMP thread per process: parallelism comes from evaluation workers and launcher
    jobs, never from math libraries oversubscribing the cores. At package import (before numpy
    or torch load) a user's own setting is kept under kernels=native (pinned kernels set one
    thread); evaluation workers force one thread."""
    for var in THREAD_VARIABLES:
        if force:
            _os.environ[var] = "1"
        else:
            _os.environ.setdefault(var, "1")


# Before anything imports numpy or torch: their kernels are chosen when they load (nsbench/kernels.py);
# it also leaves one math thread per process (pinned: always; native: unless the user set another).
_kernels.apply_from_environment()

__version__ = "0.1.0"
