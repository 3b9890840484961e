"""nsbench: novelty-guided evolution strategies on MuJoCo, as in Ramamurthy et al. (IJCNN 2020)."""

import os as _os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def limit_math_threads(force: bool = False) -> None:
    """One BLAS/OpenMP thread per process: parallelism comes from evaluation workers and launcher
    jobs, never from math libraries oversubscribing the cores. At package import (before numpy
    or torch load) a user's own setting is kept; evaluation workers force one thread."""
    for var in THREAD_VARIABLES:
        if force:
            _os.environ[var] = "1"
        else:
            _os.environ.setdefault(var, "1")


limit_math_threads()

__version__ = "0.1.0"
