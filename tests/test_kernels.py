"""nsbench.kernels names the kernels a run's numbers depend on, as the libraries chose them."""

import json
import os
import subprocess
import sys

import pytest

from nsbench import kernels

PROBE = "import json; from nsbench.kernels import kernels; print(json.dumps(kernels()))"


def _kernels_under(**env) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE], env={**os.environ, **env},
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_blas_names_the_kernel_family_openblas_runs():
    # OPENBLAS_CORETYPE forces a family; Sandybridge (AVX) runs on every CPU these tests meet
    assert kernels.blas().startswith("openblas ")
    assert _kernels_under(OPENBLAS_CORETYPE="Sandybridge")["blas"] == "openblas Sandybridge"


def test_numpy_simd_names_the_dispatch_targets_left_to_numpy():
    here = kernels.numpy_simd()
    if here == "baseline":
        pytest.skip("this CPU offers numpy none of its dispatch targets")
    assert _kernels_under(NPY_DISABLE_CPU_FEATURES=here)["numpy_simd"] == "baseline"


def test_torch_cpu_names_the_capability_torch_dispatches_to():
    assert _kernels_under(ATEN_CPU_CAPABILITY="default")["torch_cpu"] == "DEFAULT"
    assert kernels.torch_cpu() != "" and kernels.kernels()["machine"]
