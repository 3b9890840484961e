"""Which floating-point kernels this process computes with: what a run's numbers depend on beyond
its config, seed and package versions.

numpy's BLAS (OpenBLAS) picks its matrix kernels at start-up by CPU, numpy dispatches its own
loops to the widest SIMD the CPU offers, and torch does the same for its CPU kernels. Each choice
sums in another order, and a 1000-step MuJoCo episode grows a last-bit difference into another
return: HalfCheetah seed 0's first centre return is 110.04 with OpenBLAS's Haswell kernels, 97.47
with its Sandybridge ones and 72.51 with Nehalem's, on one machine (2026-12-18). So a run is bit
for bit reproducible on machines whose kernels match; `run.json` records them ("kernels") and
bundles carry them (`run.kernels.*`), so a reader knows which runs can be replayed where.
"""

from __future__ import annotations

import platform
from pathlib import Path


def cpu_model() -> str | None:
    """The CPU's model name (Linux /proc/cpuinfo; platform.processor() elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def blas() -> str | None:
    """numpy's BLAS as "<library> <kernel family>", e.g. "openblas Haswell" (threadpoolctl)."""
    import numpy  # noqa: F401  (threadpoolctl sees only the libraries already loaded)
    from threadpoolctl import threadpool_info

    found = [f"{lib['internal_api']} {lib.get('architecture') or '?'}"
             for lib in threadpool_info() if lib.get("user_api") == "blas"]
    return "; ".join(sorted(set(found))) or None


def numpy_simd() -> str:
    """The SIMD targets numpy dispatches to on this CPU, e.g. "X86_V3" (AVX2) or
    "X86_V3 X86_V4 AVX512_ICL" (AVX-512): its compiled dispatch targets the CPU supports."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy 1.x
        from numpy.core import _multiarray_umath as umath

    features = umath.__cpu_features__
    return " ".join(t for t in umath.__cpu_dispatch__ if features.get(t)) or "baseline"


def torch_cpu() -> str:
    """torch's CPU kernel capability (e.g. "AVX2", "AVX512", "DEFAULT")."""
    import torch

    return torch.backends.cpu.get_cpu_capability()


def kernels() -> dict:
    """This process's kernel choices, as `run.json` records them."""
    return {"machine": platform.machine(), "cpu": cpu_model(), "blas": blas(),
            "numpy_simd": numpy_simd(), "torch_cpu": torch_cpu()}
