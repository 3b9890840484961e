"""Which floating-point kernels this process computes with, and the policy that chooses them:
what a run's numbers depend on beyond its config, seed and package versions.

numpy's BLAS (OpenBLAS) picks its matrix kernels at start-up by CPU, numpy dispatches its own
loops to the widest SIMD the CPU offers, torch does the same for its CPU kernels and MKL (torch's
BLAS) for its matrix products. Each choice sums in another order, and a 1000-step MuJoCo episode
grows a last-bit difference into another return: HalfCheetah seed 0's first centre return is
110.04 with OpenBLAS's Haswell kernels, 97.47 with its Sandybridge ones and 72.51 with Nehalem's,
on one machine (2026-12-18).

So by default (`kernels=pinned`) nsbench pins every one of those choices to one kernel set per
architecture family before numpy or torch load, in every process a run uses: on x86-64 with AVX2
and FMA (x86-64-v3) OpenBLAS's Haswell kernels, numpy's X86_V3 loops (its AVX-512 ones off),
torch's AVX2 capability, MKL's COMPATIBLE branch (the only one MKL honours on every vendor's CPU)
and oneDNN capped at AVX2, with one math thread. A user's own setting of these variables is
overridden. The same config and seed then give the same numbers on every such machine.
`kernels=native` leaves the libraries their own choice (the machine's fastest kernels) and is
recorded as such. The policy reaches worker processes through NSBENCH_KERNELS.

`run.json` records the policy and the kernels ("kernels"), bundles carry them (`run.kernels.*`),
and a run is resumed only under the policy it started with (runner.py).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import warnings
from importlib import metadata
from pathlib import Path

from nsbench.core.threads import THREAD_VARIABLES

POLICIES = ("pinned", "native")
POLICY_VARIABLE = "NSBENCH_KERNELS"  # how the policy reaches worker processes (and scripts)
# numpy's x86-64-v3 level (AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE) as /proc/cpuinfo names it
X86_64_V3_FLAGS = ("avx", "avx2", "fma", "bmi1", "bmi2", "f16c", "abm", "movbe")
# per family: what each library is told before it loads, and what it then reports (kernels())
PINNED = {"x86_64-v3": {"OPENBLAS_CORETYPE": "Haswell", "NPY_ENABLE_CPU_FEATURES": "X86_V3",
                        "ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "COMPATIBLE", "ONEDNN_MAX_CPU_ISA": "AVX2"}}
EXPECTED = {"x86_64-v3": {"blas": "openblas Haswell", "numpy_simd": "X86_V3", "torch_cpu": "AVX2",
                          "mkl_cbwr": "COMPATIBLE"}}
CLEARED = ("NPY_DISABLE_CPU_FEATURES", "MKL_ENABLE_INSTRUCTIONS", "MKL_DEBUG_CPU_TYPE")  # would undo a pin
KERNEL_VARIABLES = (*PINNED["x86_64-v3"], *CLEARED, *THREAD_VARIABLES)  # what apply() may change
MARK_VARIABLE = "NSBENCH_KERNELS_SET"  # {variable: [its value before nsbench, the value nsbench set]}
WARNED_VARIABLE = "NSBENCH_KERNELS_WARNED"  # why pinned could not be had, once said in this launch
PINNED_NUMPY = (2, 4)  # the first numpy whose dispatch targets are named X86_V3, X86_V4, ...
# the recorded keys that decide the arithmetic (the CPU's name does not): a run's identity in a bundle,
# what a resume compares (policy, mkl_cbwr since kernels=pinned); torch's only for runs with a torch model
ARITHMETIC, TORCH_KEYS = ("machine", "blas", "numpy_simd", "torch_cpu", "policy", "mkl_cbwr"), ("torch_cpu", "mkl_cbwr")


class KernelWarning(UserWarning):
    """Kernels that could not be pinned: this process's runs are recorded as kernels=native."""


# what apply() did in this process: the policy in effect, why pinned could not be had, the user's
# variables before nsbench set any, and the MKL branch torch loaded (or will load) with
_state: dict = {"policy": None, "family": None, "why": None, "saved": {}, "mkl_cbwr": None}


def family() -> str | None:
    """The architecture family this CPU belongs to, if nsbench has a pinned kernel set for it."""
    if sys.platform != "linux" or platform.machine() not in ("x86_64", "AMD64"):
        return None
    try:
        flags = next((line.split(":", 1)[1].split() for line in Path("/proc/cpuinfo").read_text().splitlines()
                      if line.startswith("flags")), [])
    except OSError:
        return None
    return "x86_64-v3" if set(X86_64_V3_FLAGS) <= set(flags) else None


def _numpy_version() -> tuple[int, int]:
    try:
        return tuple(int(p) for p in metadata.version("numpy").split(".")[:2])
    except (metadata.PackageNotFoundError, ValueError):
        return (0, 0)


def _unpinnable(fam: str | None) -> str | None:
    """Why this process cannot compute with a pinned kernel set at all (None: it can)."""
    if fam is None:
        return (f"no pinned kernel set for this CPU ({platform.machine()}, {sys.platform}): nsbench pins "
                "x86-64 Linux CPUs with AVX2 and FMA only")
    if _numpy_version() < PINNED_NUMPY:
        return f"numpy {metadata.version('numpy')} names its SIMD targets otherwise: pinning needs numpy >= 2.4"
    return None


def _loaded_otherwise(fam: str) -> list[str]:
    """The kernels that libraries already imported chose otherwise than the pinned set (torch's only
    where torch is loaded: a run that trains no torch model never imports it)."""
    want, found = EXPECTED[fam], []
    if "numpy" in sys.modules:
        if blas() != want["blas"]:
            found.append(f"numpy's BLAS ({blas()})")
        if numpy_simd() != want["numpy_simd"]:
            found.append(f"numpy's SIMD loops ({numpy_simd()})")
    if "torch" in sys.modules:
        if torch_cpu() != want["torch_cpu"]:
            found.append(f"torch's CPU kernels ({torch_cpu()})")
        if _state["mkl_cbwr"] != want["mkl_cbwr"]:
            found.append(f"torch's MKL (MKL_CBWR={_state['mkl_cbwr']})")
    return found


def _environment_before() -> dict:
    """The kernel variables as the user had them. A pinned nsbench process marks what it set
    (NSBENCH_KERNELS_SET), so a child process that runs native puts back the user's values, not
    the parent's pins; a variable set again since (a value other than the pin) is the user's own."""
    try:
        mark = json.loads(os.environ.get(MARK_VARIABLE) or "{}")
    except ValueError:
        mark = {}
    before = {}
    for var in KERNEL_VARIABLES:
        now = os.environ.get(var)
        entry = mark.get(var) if isinstance(mark, dict) else None
        was, pinned = entry if isinstance(entry, list) and len(entry) == 2 else (now, now)  # a damaged mark: as set
        before[var] = was if now == pinned else now
    return before


def user_environment() -> dict:
    """os.environ as the user had it before nsbench pinned anything (no marks, no pins): what a
    process started from a fresh shell would see."""
    policy()
    env = {k: v for k, v in os.environ.items() if not k.startswith(POLICY_VARIABLE)}
    for var, value in _state["saved"].items():
        if value is None:
            env.pop(var, None)
        else:
            env[var] = value
    return env


def _restore(saved: dict) -> None:
    """The kernel variables back as the user had them (the machine's own kernels)."""
    for var, value in saved.items():
        if value is None:
            os.environ.pop(var, None)
        else:
            os.environ[var] = value
    for var in THREAD_VARIABLES:  # one math thread per process either way (nsbench.core.threads)
        os.environ.setdefault(var, "1")
    os.environ.pop(MARK_VARIABLE, None)
    if "torch" not in sys.modules:
        _state["mkl_cbwr"] = os.environ.get("MKL_CBWR") or "AUTO"


def _fall_back(why: str) -> None:
    """kernels=pinned cannot be had: record native, with why, and say so once per launch (worker
    processes inherit the note and stay quiet)."""
    _state.update(policy="native", why=why)
    if os.environ.get(WARNED_VARIABLE) != why:
        os.environ[WARNED_VARIABLE] = why
        warnings.warn(f"nsbench: kernels=pinned: {why}; this process's runs are recorded as kernels=native",
                      KernelWarning, stacklevel=3)


def apply(policy: str) -> None:
    """Choose this process's kernels: `pinned` sets the family's variables (a user's own overridden),
    `native` puts back what the environment had. Takes effect for libraries not yet imported; those
    already imported keep their choice, and a pinned policy they break is warned about once and
    recorded as native."""
    if policy not in POLICIES:
        raise ValueError(f"kernels={policy!r}: allowed: {', '.join(POLICIES)}")
    saved = _state["saved"]
    if not saved:
        saved.update(_environment_before())
    if _state["mkl_cbwr"] is None:  # MKL reads it when torch loads: what a torch loaded before us saw
        _state["mkl_cbwr"] = os.environ.get("MKL_CBWR") or "AUTO"
    fam = family()
    _state.update(policy=policy, family=fam, why=None)
    os.environ[POLICY_VARIABLE] = policy
    if policy == "native":
        _restore(saved)
        return
    why = _unpinnable(fam)
    if why is not None:  # not even a parent's pins stay: on this CPU or numpy they may not load at all
        _restore(saved)
        _fall_back(why)
        return
    for var in CLEARED:
        os.environ.pop(var, None)
    os.environ.update(PINNED[fam])
    for var in THREAD_VARIABLES:
        os.environ[var] = "1"
    os.environ[MARK_VARIABLE] = json.dumps({var: [before, os.environ.get(var)] for var, before in saved.items()})
    if "torch" not in sys.modules:
        _state["mkl_cbwr"] = PINNED[fam]["MKL_CBWR"]
    otherwise = _loaded_otherwise(fam)
    if otherwise:
        _fall_back(f"imported before nsbench, so not pinned: {'; '.join(otherwise)} (import nsbench before numpy "
                   "and torch)")


def verify() -> str:
    """The policy in effect, checked against what the libraries report now that they are loaded:
    a numpy on another BLAS (conda's MKL, a distribution's OpenBLAS without run-time dispatch) or
    a library that ignored its variable computes with other kernels, so the run is recorded as
    native, with what differed. Imports numpy; torch is checked where loaded, never imported for it."""
    if policy() == "pinned":
        import numpy  # noqa: F401

        otherwise = _loaded_otherwise(_state["family"])
        if otherwise:
            _fall_back(f"the libraries did not take the pinned kernels: {'; '.join(otherwise)}")
    return _state["policy"]


def policy() -> str:
    """The policy in effect in this process: pinned only if every kernel choice was pinned."""
    if _state["policy"] is None:
        apply(os.environ.get(POLICY_VARIABLE) or "pinned")
    return _state["policy"]


def unpinned() -> str | None:
    """Why kernels=pinned could not be had in this process (None: it was, or was not asked for)."""
    policy()
    return _state["why"]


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


def label(recorded: dict | None) -> str:
    """A run's recorded kernels in a few words, as the reports count them (pure: reads no library)."""
    if not recorded:
        return "not recorded (before 2026-12-18)"
    if recorded.get("policy") == "pinned":
        return f"pinned ({recorded.get('family')})"
    parts = [recorded.get("blas"), f"numpy {recorded.get('numpy_simd')}"] + [  # torch's: an ES or kNN run has none
        f"{name} {recorded[k]}" for name, k in (("torch", "torch_cpu"), ("MKL", "mkl_cbwr")) if recorded.get(k)]
    return f"native ({', '.join(str(p) for p in parts)})"


def apply_from_environment() -> None:
    """At nsbench's import: the policy NSBENCH_KERNELS names (a parent process's, or the user's),
    else pinned; an unknown name is warned about and pinned."""
    asked = os.environ.get(POLICY_VARIABLE) or "pinned"
    if asked not in POLICIES:
        warnings.warn(f"nsbench: {POLICY_VARIABLE}={asked!r}: allowed: {', '.join(POLICIES)}; using pinned",
                      KernelWarning, stacklevel=2)
        asked = "pinned"
    apply(asked)


def kernels() -> dict:
    """This process's kernel policy and choices, as `run.json` records them ("unpinned": why pinned
    could not be had). torch's (TORCH_KEYS) only where torch is loaded: an ES or kNN run never imports it."""
    found = {"policy": verify(), "family": _state["family"], "machine": platform.machine(), "cpu": cpu_model(),
             "blas": blas(), "numpy_simd": numpy_simd()}
    if "torch" in sys.modules:
        found.update(torch_cpu=torch_cpu(), mkl_cbwr=_state["mkl_cbwr"])
    found["onednn_isa"] = os.environ.get("ONEDNN_MAX_CPU_ISA") or "ALL"
    if _state["why"]:
        found["unpinned"] = _state["why"]
    return found
