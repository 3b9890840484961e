"""nsbench: novelty-guided evolution strategies on MuJoCo, as in Ramamurthy et al. (IJCNN 2020)."""

import os as _os

# One BLAS/OpenMP thread per process: parallelism comes from evaluation workers and launcher
# jobs, never from math libraries oversubscribing the cores. Set at package import, which
# `python -m nsbench...` does before numpy or torch load; worker processes inherit it.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
