"""nsbench.core.kernels: pinned kernels give the same numbers whatever kernels the environment forces;
native ones are the libraries' own choice, named as they chose them."""

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from nsbench.core import kernels

# as in an AE run: torch loaded (after nsbench, so pinned) by the time run.json records the kernels
PROBE = "import json; from nsbench.core.kernels import kernels; import torch; print(json.dumps(kernels()))"

# Three tiny HalfCheetah runs in one process, each with two evaluation workers: the policy forward
# and ES step (OpenBLAS, numpy's loops), the AE (torch, MKL) and kNN (OpenBLAS, numpy's partition);
# every metric but the timings. (At full size, under every setting: test_kernels_slow.py.)
RUNS = """
import json, sys, tempfile
import nsbench
import pandas as pd
from nsbench.config.store import compose_config
from nsbench.core.kernels import kernels
from nsbench.core.metrics import TIMING
from nsbench.run.runner import run

out = {}
for method in ("nsr_ae", "ns_ae", "ns_knn"):
    cfg = compose_config(["env=half_cheetah", f"method={method}", "budget=smoke", "rerun=off", "quiet=true",
                          "plot=false", "workers=2", "checkpoint_every=0", "generations=3", *sys.argv[1:]])
    with tempfile.TemporaryDirectory() as d:
        run(cfg, d)
        out[method] = pd.read_csv(f"{d}/metrics.csv").drop(columns=list(TIMING)).to_dict("list")
out["kernels"] = kernels()  # torch loaded by the AE runs, as by the time an AE run's run.json records them
print(json.dumps(out))
"""

# What a user's environment, or another CPU, could make the libraries choose (issue 48's table)
FORCED = {"OpenBLAS Sandybridge": {"OPENBLAS_CORETYPE": "Sandybridge"},
          "OpenBLAS Nehalem": {"OPENBLAS_CORETYPE": "Nehalem"},
          "OpenBLAS Prescott": {"OPENBLAS_CORETYPE": "Prescott"},
          "numpy's baseline loops": {"NPY_DISABLE_CPU_FEATURES": "X86_V3"},
          "torch's default capability": {"ATEN_CPU_CAPABILITY": "default"},
          "MKL's automatic branch": {"MKL_CBWR": "AUTO"},
          "two math threads": {"OMP_NUM_THREADS": "2", "OPENBLAS_NUM_THREADS": "2", "MKL_NUM_THREADS": "2"}}
PINNABLE = pytest.mark.skipif(kernels.family() is None, reason="nsbench has no pinned kernel set for this CPU")


def _under(code: str, *args, **env) -> dict:
    """The code's last line of JSON, run as from a fresh shell (no nsbench parent's marks) with env."""
    out = subprocess.run([sys.executable, "-c", code, *args], env={**kernels.user_environment(), **env},
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def _runs_under(settings: dict, policy: str) -> dict:
    """{setting name: the probe's output}, two processes at a time (the machine's two cores)."""
    with ThreadPoolExecutor(2) as pool:
        done = {name: pool.submit(_under, RUNS, f"kernels={policy}", NSBENCH_KERNELS=policy, **env)
                for name, env in settings.items()}
        return {name: f.result() for name, f in done.items()}


def _differing(a: dict, b: dict) -> list[str]:
    return [f"{m}.{col}" for m in ("nsr_ae", "ns_ae", "ns_knn") for col in a[m] if a[m][col] != b[m][col]]


@PINNABLE
def test_pinned_kernels_give_the_same_numbers_whatever_the_environment_forces():
    """The user's (or the CPU's) kernel choice is overridden: every metric of the default method,
    NS-AE and NS-kNN is bit for bit the plain run's under each forced setting."""
    found = _runs_under({"plain": {}, **FORCED}, "pinned")
    plain = found.pop("plain")
    assert plain["kernels"]["policy"] == "pinned" and plain["kernels"]["mkl_cbwr"] == "COMPATIBLE"
    for name, other in found.items():
        assert other["kernels"] == plain["kernels"], name
        assert _differing(plain, other) == [], f"{name}: these metrics changed under pinned kernels"


@PINNABLE
def test_the_forced_settings_do_change_native_numbers():
    """The check above is not empty: left to the environment (kernels=native), each of OpenBLAS's
    other kernels and numpy's baseline loops changes every method's numbers, and torch's default
    capability the AE's. (MKL's branch and the thread count: the two tests below.)"""
    moving = {k: v for k, v in FORCED.items() if k.startswith(("OpenBLAS", "numpy", "torch"))}
    found = _runs_under({"plain": {}, **moving}, "native")
    plain = found.pop("plain")
    assert plain["kernels"]["policy"] == "native"
    for name, other in found.items():
        changed = {c.split(".")[0] for c in _differing(plain, other)}
        want = {"nsr_ae", "ns_ae"} if name.startswith("torch") else {"nsr_ae", "ns_ae", "ns_knn"}
        assert want <= changed, (name, changed)


# torch's MKL on a float64 product and its thread count, as a run's process would see them
MKL = """
import hashlib, json, nsbench, torch
torch.manual_seed(0)
x, w = torch.randn(50, 300, dtype=torch.float64), torch.randn(300, 64, dtype=torch.float64)
print(json.dumps({"product": hashlib.sha256((x @ w).numpy().tobytes()).hexdigest(), "threads": torch.get_num_threads()}))
"""


@PINNABLE
def test_pinned_mkl_takes_its_compatible_branch_whatever_the_environment_says():
    """MKL's automatic branch and its COMPATIBLE one sum a float64 product differently on this
    CPU (native shows it); pinned computes COMPATIBLE's bits with MKL_CBWR=AUTO forced."""
    auto = _under(MKL, NSBENCH_KERNELS="native", MKL_CBWR="AUTO")["product"]
    compatible = _under(MKL, NSBENCH_KERNELS="native", MKL_CBWR="COMPATIBLE")["product"]
    if auto == compatible:
        pytest.skip("MKL's automatic branch is its COMPATIBLE one on this CPU")
    assert _under(MKL, NSBENCH_KERNELS="pinned", MKL_CBWR="AUTO")["product"] == compatible


@PINNABLE
def test_pinned_runs_one_math_thread_whatever_the_environment_says():
    forced = FORCED["two math threads"]
    assert _under(MKL, NSBENCH_KERNELS="native", **forced)["threads"] == 2
    assert _under(MKL, NSBENCH_KERNELS="pinned", **forced)["threads"] == 1


def test_a_process_that_cannot_pin_puts_back_the_users_environment():
    """On a CPU without a pinned set (ARM, no AVX2) a worker must not keep its parent's pins (numpy
    refuses X86_V3 where the CPU lacks it): the user's variables come back, the run is native, and
    the launch is warned once."""
    code = ("import json, os, warnings; import nsbench.core.kernels as k; k.family = lambda: None; "
            "warnings.simplefilter('always'); k.apply('pinned'); "
            "print(json.dumps({'env': os.environ.get('NPY_ENABLE_CPU_FEATURES'), 'coretype': os.environ.get("
            "'OPENBLAS_CORETYPE'), 'policy': k.policy(), 'why': k.unpinned()}))")
    found = _under(code, NSBENCH_KERNELS="pinned", OPENBLAS_CORETYPE="Sandybridge")
    assert found["env"] is None and found["coretype"] == "Sandybridge" and found["policy"] == "native"
    assert found["why"].startswith("no pinned kernel set for this CPU")


@PINNABLE
def test_a_library_that_ignored_its_pin_is_found_and_recorded_native():
    """The pin is checked against what the libraries report once loaded (a numpy on another BLAS
    would ignore OPENBLAS_CORETYPE): here torch's capability changed behind nsbench's back."""
    code = "import os; import nsbench; os.environ['ATEN_CPU_CAPABILITY'] = 'default'; " + PROBE.replace("import json; ", "import json; import nsbench; ")
    found = _under(code)
    assert found["policy"] == "native" and found["torch_cpu"] == "DEFAULT"
    assert found["unpinned"] == "the libraries did not take the pinned kernels: torch's CPU kernels (DEFAULT)"


def test_native_names_the_kernel_family_openblas_runs():
    # OPENBLAS_CORETYPE forces a family; Sandybridge (AVX) runs on every CPU these tests meet
    assert kernels.blas().startswith("openblas ")
    found = _under(PROBE, NSBENCH_KERNELS="native", OPENBLAS_CORETYPE="Sandybridge")
    assert found["blas"] == "openblas Sandybridge" and found["policy"] == "native"


def test_native_numpy_simd_names_the_dispatch_targets_left_to_numpy():
    here = _under(PROBE, NSBENCH_KERNELS="native")["numpy_simd"]
    if here == "baseline":
        pytest.skip("this CPU offers numpy none of its dispatch targets")
    assert _under(PROBE, NSBENCH_KERNELS="native", NPY_DISABLE_CPU_FEATURES=here)["numpy_simd"] == "baseline"


def test_a_process_without_torch_records_no_torch_kernels_and_never_imports_it():
    """An ES or kNN run trains no torch model: torch's kernels decide none of its numbers."""
    code = ("import json, sys; from nsbench.core.kernels import kernels; k = kernels(); "
            "k['torch'] = 'torch' in sys.modules; print(json.dumps(k))")
    found = _under(code)
    assert found["torch"] is False and "torch_cpu" not in found and "mkl_cbwr" not in found and found["blas"]


def test_native_torch_cpu_names_the_capability_torch_dispatches_to():
    assert _under(PROBE, NSBENCH_KERNELS="native", ATEN_CPU_CAPABILITY="default")["torch_cpu"] == "DEFAULT"
    assert kernels.torch_cpu() != "" and kernels.kernels()["machine"]


@PINNABLE
def test_pinned_overrides_what_the_user_forced():
    found = _under(PROBE, OPENBLAS_CORETYPE="Sandybridge", ATEN_CPU_CAPABILITY="default", MKL_CBWR="AUTO",
                   NPY_DISABLE_CPU_FEATURES="X86_V3")
    assert found == {**found, "policy": "pinned", "family": "x86_64-v3", "blas": "openblas Haswell",
                     "numpy_simd": "X86_V3", "torch_cpu": "AVX2", "mkl_cbwr": "COMPATIBLE"}


@PINNABLE
def test_numpy_imported_before_nsbench_is_named_and_the_run_recorded_native():
    code = "import numpy; " + PROBE
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "OPENBLAS_CORETYPE": "Sandybridge"},
                         capture_output=True, text=True, check=True)
    found = json.loads(out.stdout)
    assert found["policy"] == "native" and "numpy's BLAS (openblas Sandybridge)" in found["unpinned"]
    assert "imported before nsbench, so not pinned: numpy's BLAS (openblas Sandybridge)" in out.stderr


def test_kernels_on_the_command_line_choose_the_policy_and_one_launch_has_one(tmp_path):
    """kernels=native from the command line is applied before numpy loads and recorded; a sweep
    over kernels= in one process is refused at its second policy (one line, exit 2), its first kept."""
    from tests.helpers import run_cli

    smoke = ("budget=smoke", "env=inverted_pendulum", "method=es", "rerun=off", "quiet=true", "plot=false",
             "generations=1")
    run_cli(*smoke, "kernels=native", f"hydra.run.dir={tmp_path / 'native'}")
    assert json.loads((tmp_path / "native" / "run.json").read_text())["kernels"]["policy"] == "native"
    out = run_cli("-m", *smoke, "kernels=pinned,native", f"hydra.sweep.dir={tmp_path / 'both'}",
                  "hydra.sweep.subdir=${kernels}", check=False)
    assert out.returncode == 2, out.stderr
    line = out.stderr.strip().splitlines()[-1]
    assert line.startswith("nsbench: error: kernels=native: this process computes with kernels=pinned"), line
    assert json.loads((tmp_path / "both" / "pinned" / "run.json").read_text())["kernels"]["policy"] == "pinned"
    assert not (tmp_path / "both" / "native" / "run.json").exists()
