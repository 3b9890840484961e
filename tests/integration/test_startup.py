"""What a command loads before it does anything: `--help` and `import nsbench.config` load none of
the heavy libraries (a run loads what it needs, when it needs it)."""

import subprocess
import sys

import pytest

from tests.helpers import ROOT

HEAVY = ("torch", "scipy", "mujoco", "rerun", "pandas", "jax", "matplotlib")
REPORT = f"import sys; print(' '.join(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr)"


def _loaded(code: str) -> tuple[str, list[str]]:
    proc = subprocess.run([sys.executable, "-c", code + "\n" + REPORT], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout, proc.stderr.split()


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_help_loads_no_heavy_library(flag):
    out, loaded = _loaded(f"import runpy, sys; sys.argv = ['nsbench', {flag!r}]\n"
                          "runpy.run_module('nsbench', run_name='__main__')")
    assert "== Config groups (group=option) ==" in out and loaded == []


def test_the_config_package_loads_no_heavy_library():
    _, loaded = _loaded("import nsbench.config, nsbench.config.store, nsbench.config.compose")
    assert loaded == []


def test_a_run_loads_torch_and_mujoco_only_once_it_runs():
    """The CLI module itself (Hydra's adapter) is as light: the run's modules load inside the task."""
    _, loaded = _loaded("import nsbench.launch.cli, nsbench.launch.relaunch, nsbench.launch.folders")
    assert loaded == []
