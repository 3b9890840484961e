"""scripts/gpu_check.sh rehearsed on this CPU: with tiny sizes and no network it writes every
step's JSON line to its output folder as it goes; without the packages a GPU machine lacks, and
without their wheels, it stops at once with one line."""

import json
import os
import shutil
import subprocess

import pytest

from tests.helpers import ROOT

SCRIPT = ROOT / "scripts" / "gpu_check.sh"


def _network_less() -> list[str]:
    """`unshare -n`: the rehearsal without network, as on the GPU machine; skipped where it cannot be."""
    if not shutil.which("unshare"):
        pytest.skip("no unshare on this machine: the rehearsal needs a network-less namespace")
    probe = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"unshare -n is not allowed here ({probe.stderr.strip()[:120]}): the rehearsal needs it")
    return ["unshare", "-n"]


def _listed(name: str) -> list[str]:
    """The distribution names of scripts/gpu_wheels.txt or gpu_image.txt (no pins, no comments)."""
    lines = (ROOT / "scripts" / name).read_text().splitlines()
    return [x.split("#")[0].split("==")[0].strip() for x in lines if x.split("#")[0].strip()]


GPU_MACHINE = ROOT / "tests" / "integration" / "gpu_machine"  # its sitecustomize: only the listed packages import


def _as_on_the_gpu_machine(allowed: list[str]) -> dict:
    """The environment of a process that imports as on the GPU machine (gpu_machine/sitecustomize.py)."""
    return {**os.environ, "PYTHONPATH": f"{GPU_MACHINE}:{ROOT}", "GPU_MACHINE_PACKAGES": ",".join(allowed)}


def _imports_as_on_the_gpu_machine(tmp_path, allowed: list[str]):
    import sys

    return subprocess.run([sys.executable, "-m", "nsbench.bench.gpu_check", "imports", str(tmp_path)], cwd=ROOT,
                          capture_output=True, text=True, env=_as_on_the_gpu_machine(allowed), timeout=600)


def test_the_carried_wheels_and_the_image_hold_everything_the_gpu_steps_import(tmp_path):
    """The wheels are installed with --no-deps beside the image's packages: a package that neither
    has would fail every step after the first on the GPU machine (the rehearsal below runs every
    step so, lazy imports included)."""
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    proc = _imports_as_on_the_gpu_machine(tmp_path, _listed("gpu_wheels.txt") + _listed("gpu_image.txt"))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    line = json.loads((tmp_path / "gpu_check.jsonl").read_text())
    assert line["step"] == "imports" and line["ok"]


@pytest.mark.parametrize("left_out,missing", [("gymnasium", "gymnasium"), ("mujoco-mjx", "mujoco.mjx")])
def test_a_wheel_left_out_of_the_carried_set_stops_the_imports_step_in_one_line_naming_it(tmp_path, left_out,
                                                                                         missing):
    """mujoco.mjx shares its top-level name with mujoco: judged by the distribution of its own files."""
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    wheels = [w for w in _listed("gpu_wheels.txt") if w != left_out]
    proc = _imports_as_on_the_gpu_machine(tmp_path, wheels + _listed("gpu_image.txt"))
    assert proc.returncode == 3
    line = json.loads((tmp_path / "gpu_check.jsonl").read_text())
    assert line["ok"] is False and line["missing"] == missing
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"gpu_check: imports: ModuleNotFoundError: No module named '{missing}' "
                           f"(its distribution {left_out} is neither carried") and last.endswith(
        "(neither scripts/gpu_wheels.txt nor the machine has it)"), last


def test_the_carried_set_is_pinned_to_the_tested_versions_and_names_no_package_twice():
    from importlib.metadata import version

    lines = [x.split("#")[0].strip() for x in (ROOT / "scripts" / "gpu_wheels.txt").read_text().splitlines()]
    pins = dict(x.split("==") for x in lines if x)
    assert len(pins) == len([x for x in lines if x])
    assert not set(pins) & set(_listed("gpu_image.txt"))  # carried only what the image lacks
    for name, pinned in pins.items():
        assert version(name) == pinned, name  # the versions this environment tests


def test_without_the_packages_or_their_wheels_it_stops_in_one_line(tmp_path):
    bare = shutil.which("python3")
    if bare is None or subprocess.run([bare, "-c", "import mujoco"], capture_output=True).returncode == 0:
        pytest.skip("no Python without mujoco on this machine to stand for a GPU machine's")
    (tmp_path / "wheels").mkdir()
    proc = subprocess.run(["bash", str(SCRIPT), str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "PYTHON": bare, "WHEELS": str(tmp_path / "wheels")}, timeout=120)
    assert proc.returncode == 3
    assert proc.stdout.strip().splitlines() == [
        f"gpu_check: mujoco, mujoco-mjx, gymnasium or hydra missing and no wheels in {tmp_path / 'wheels'}/ "
        f"(scripts/gpu_check.sh download, then carry {tmp_path / 'wheels'})"]


def test_make_bench_gpu_without_a_venv_goes_to_the_carried_wheels_and_stops_in_one_line_without_them(tmp_path):
    """On a GPU machine (no .venv, no index) make bench-gpu installs from wheels/, never from the index."""
    bare = shutil.which("python3")
    if bare is None or subprocess.run([bare, "-c", "import mujoco"], capture_output=True).returncode == 0:
        pytest.skip("no Python without mujoco on this machine to stand for a GPU machine's")
    (tmp_path / "wheels").mkdir()
    proc = subprocess.run(["make", "--no-print-directory", "bench-gpu", f"VENV={tmp_path / 'no-venv'}",
                           f"WHEELS={tmp_path / 'wheels'}", f"GPU_PYTHON={bare}", f"RESULTS={tmp_path / 'results'}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and not (tmp_path / "no-venv").exists()
    assert proc.stdout.strip().splitlines() == [
        f"gpu_check: mujoco, mujoco-mjx, gymnasium or hydra missing and no wheels in {tmp_path / 'wheels'}/ "
        f"(scripts/gpu_check.sh download, then carry {tmp_path / 'wheels'})"]


def test_a_tiny_rehearsal_writes_every_steps_json_line(tmp_path):
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    import sys

    out = tmp_path / "out"
    limits = "precheck=120 versions=300 imports=300 parity=300 parity_read=60 worlds=400 fleet=400"
    env = {**_as_on_the_gpu_machine(_listed("gpu_wheels.txt") + _listed("gpu_image.txt")), "PYTHON": sys.executable,
           "GPU_CHECK_TINY": "1", "GPU_CHECK_PARITY": "NSBenchPointMaze", "GPU_CHECK_LIMITS": limits}
    proc = subprocess.run([*_network_less(), "bash", str(SCRIPT), str(out)], cwd=ROOT, capture_output=True,
                          text=True, env=env, timeout=1500)
    lines = [json.loads(x) for x in (out / "gpu_check.jsonl").read_text().splitlines()]
    steps = [x["step"] for x in lines]
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert steps == ["versions", "imports", "parity", "worlds", "worlds", "fleet_generation", "fleet_generation",
                     "fleet"], steps  # every step ran as on the GPU machine: only the listed packages importable
    assert lines[0]["ok"] and lines[1]["ok"] and lines[2]["ok"] and lines[2]["tests"] == 1 and lines[2]["skipped"] == 0
    assert lines[2]["tolerances"] == "cpu"
    assert {x["task"] for x in lines[3:5]} == {"hopper", "half_cheetah"} and all(x["member_steps_per_s"] > 0 for x in lines[3:5])
    assert [x["generation"] for x in lines[5:7]] == [1, 2] and lines[5]["includes_compile"]
    assert lines[7]["runs"] == 2 and 0 <= lines[7]["outside_physics_share"] <= 1
    assert (out / "log.txt").exists() and (out / "nvidia-smi.txt").exists() and (out / "versions.txt").exists()


def test_the_scripts_limits_add_up_to_under_six_minutes():
    """Every command of the script runs under a limit of LIMITS, and GRACE seconds after its TERM it
    is killed: the whole check cannot pass 6 minutes, compiles included."""
    text = SCRIPT.read_text()
    limits = dict(kv.split("=") for kv in text.split('\nLIMITS="')[1].split('"')[0].split())
    grace = int(text.split("\nGRACE=")[1].split()[0])
    uses = [line.split("limited ")[1].split()[0] for line in text.splitlines()
            if "limited " in line and line.split("limited ")[1].split()[0].isidentifier()]
    steps = [line.split()[1] for line in text.splitlines() if line.startswith("step ")]
    assert sorted(uses + steps) == sorted(limits), (uses, steps)  # every limit used once, nothing unlimited
    assert sum(int(v) for v in limits.values()) + grace * len(limits) <= 360
    assert "timeout" not in text.replace("timeout -k", "").replace("# ", "")  # no timeout outside limited()


def test_an_out_dir_that_holds_a_checks_results_is_refused_in_one_line(tmp_path):
    (tmp_path / "gpu_check.jsonl").write_text('{"step": "versions", "ok": true}\n')
    proc = subprocess.run(["bash", str(SCRIPT), str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stdout.strip().splitlines() == [
        f"gpu_check: {tmp_path} already holds a check's results (gpu_check.jsonl): give another OUT_DIR"]
    assert (tmp_path / "gpu_check.jsonl").read_text() == '{"step": "versions", "ok": true}\n'  # kept as it was
