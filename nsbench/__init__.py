"""nsbench: novelty-guided evolution strategies on MuJoCo, as in Ramamurthy et al. (IJCNN 2020)."""

from nsbench.core import kernels as _kernels

# Before anything imports numpy or torch: their kernels are chosen when they load (nsbench/core/kernels.py);
# it also leaves one math thread per process (pinned: always; native: unless the user set another).
_kernels.apply_from_environment()

__version__ = "0.1.0"
