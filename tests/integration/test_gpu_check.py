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
    ok = shutil.which("unshare") and subprocess.run(["unshare", "-n", "true"], capture_output=True).returncode == 0
    return ["unshare", "-n"] if ok else []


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


def test_a_tiny_rehearsal_writes_every_steps_json_line(tmp_path):
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    import sys

    out = tmp_path / "out"
    env = {**os.environ, "PYTHON": sys.executable, "GPU_CHECK_TINY": "1", "GPU_CHECK_PARITY": "NSBenchPointMaze",
           "GPU_CHECK_LIMITS": "300 300 400 400"}
    proc = subprocess.run([*_network_less(), "bash", str(SCRIPT), str(out)], cwd=ROOT, capture_output=True,
                          text=True, env=env, timeout=1500)
    lines = [json.loads(x) for x in (out / "gpu_check.jsonl").read_text().splitlines()]
    steps = [x["step"] for x in lines]
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert steps == ["versions", "parity", "worlds", "worlds", "fleet"], steps
    assert lines[0]["ok"] and lines[1]["ok"] and lines[1]["tests"] == 1 and lines[1]["skipped"] == 0
    assert {x["task"] for x in lines[2:4]} == {"hopper", "half_cheetah"} and all(x["member_steps_per_s"] > 0 for x in lines[2:4])
    assert lines[4]["runs"] == 2 and 0 <= lines[4]["outside_physics_share"] <= 1
    assert (out / "log.txt").exists() and (out / "nvidia-smi.txt").exists() and (out / "versions.txt").exists()
