"""One BLAS/OpenMP thread per process: parallelism comes from evaluation workers and launcher jobs,
never from math libraries oversubscribing the cores."""

from __future__ import annotations

import os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def limit_math_threads(force: bool = False) -> None:
    """At package import (before numpy or torch load) a user's own setting is kept under
    kernels=native (pinned kernels set one thread); evaluation workers force one thread."""
    for var in THREAD_VARIABLES:
        if force:
            os.environ[var] = "1"
        else:
            os.environ.setdefault(var, "1")
