"""`make`'s install step as a user meets it: .venv is reinstalled only when what pip reads changed,
and a .venv whose nsbench is another clone's is refused in one line."""

import shutil
import subprocess
import sys
from pathlib import Path

from tests.helpers import ROOT


def _clone_of_the_build(tmp_path: Path) -> Path:
    work = tmp_path / "clone"
    (work / "scripts").mkdir(parents=True)
    for name in ("Makefile", "pyproject.toml", "setup.py", "scripts/deps_id.py", "nsbench/__init__.py"):
        (work / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, work / name)  # nsbench/ too: a clone's own package must not pass the check
    return work


def _make(work: Path, *args) -> subprocess.CompletedProcess:
    return subprocess.run(["make", "--no-print-directory", *args], cwd=work, capture_output=True, text=True,
                          timeout=60)


def test_a_touched_pyproject_does_not_reinstall_a_changed_dependency_does(tmp_path):
    work = _clone_of_the_build(tmp_path)
    bin_ = work / ".venv" / "bin"
    bin_.mkdir(parents=True)
    (bin_ / "python").write_text("#!/bin/sh\nexit 0\n")  # a .venv without nsbench in it yet
    (bin_ / "python").chmod(0o755)
    pins = "torch==2.13.0 hydra-ray-launcher==1.2.2"  # the Makefile's TORCH and RAY_LAUNCHER
    deps_id = subprocess.run([sys.executable, "scripts/deps_id.py", pins], cwd=work, capture_output=True, text=True,
                             check=True).stdout.strip()
    (bin_ / f".deps-{deps_id}").touch()
    (bin_ / ".installed").touch()
    assert "pip install" not in _make(work, "-n", "run").stdout
    (work / "pyproject.toml").touch()  # an edited comment, a new tool section: nothing pip reads
    assert "pip install" not in _make(work, "-n", "run").stdout
    text = (work / "pyproject.toml").read_text()
    (work / "pyproject.toml").write_text(text.replace('"pyyaml>=6",', '"pyyaml>=6", "tqdm",'))
    assert "pip install" in _make(work, "-n", "run").stdout


def test_a_venv_of_another_clone_is_refused_in_one_line(tmp_path):
    work = _clone_of_the_build(tmp_path)
    venv = Path(sys.executable).parent.parent  # the test's own .venv: its nsbench is ROOT's
    proc = _make(work, "run", f"VENV={venv}", "ARGS=--help")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 2 and str(ROOT) in lines[0] and "not this clone" in lines[0], proc.stderr  # 2: make's own
    assert "nsbench" not in proc.stdout


def test_make_help_lists_every_target_with_what_it_does_and_installs_nothing(tmp_path):
    work = _clone_of_the_build(tmp_path)
    out = _make(work, "help")
    assert out.returncode == 0, out.stderr
    listed = {name for line in out.stdout.splitlines() for name in line.split("  ")[1].split()[1:]
              if line.startswith("  make ")}
    phony = {name for line in (ROOT / "Makefile").read_text().splitlines() if line.startswith(".PHONY:")
             for name in line.split(":", 1)[1].split()}
    assert phony - {"venv-tree"} <= listed, sorted(phony - listed)
    assert all(len(line.split(None, 2)) == 3 for line in out.stdout.splitlines())  # each with its line
    assert not (work / ".venv").exists()
