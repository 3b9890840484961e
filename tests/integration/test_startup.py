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


@pytest.mark.parametrize("method, torch", [("es", False), ("nsr_knn", False), ("ns_ae", True)])
def test_a_run_checkpoints_and_resumes_loading_torch_only_for_a_torch_model_and_pandas_never(tmp_path, method, torch):
    """torch's import is 1.4 s of a run's start-up on 2 cores and pandas' 0.5 s: an ES or kNN run
    writes its checkpoints, resumes from one and records its kernels without either. An AE run loads
    torch for its model and records torch's kernels, which decide its numbers."""
    out, loaded = _loaded(
        "from nsbench.run import runner\nfrom tests.helpers import CrashAt, smoke_config\n"
        f"cfg = smoke_config(env='inverted_pendulum', method={method!r}, generations=4, checkpoint_every=1, "
        "plot='false')\n"
        f"try:\n    runner.run(cfg, {str(tmp_path)!r}, extra_callbacks=[CrashAt(1)])\nexcept RuntimeError:\n    pass\n"
        f"info = runner.run(cfg, {str(tmp_path)!r})\n"
        "print(info['status'], [p['from_generation'] for p in info['pieces']], 'torch_cpu' in info['kernels'])")
    assert out.split("\n")[0] == f"complete [0, 2] {torch}" and loaded == (["torch", "mujoco"] if torch else ["mujoco"])
