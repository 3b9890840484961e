"""The package as a user installs it on a cluster: a wheel (not editable) in a fresh virtual
environment, used from an empty folder: a run, a sweep, a figure, and the user's own configs.

The fresh environment gets the wheel with `--no-deps` and borrows the third-party packages of
the test's own environment through a .pth file (same versions, no download of torch); set
NSBENCH_WHEEL_FULL_INSTALL=1 to let pip install the dependencies from the index instead.
"""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pandas as pd
import pytest

from tests.helpers import ROOT


def _sh(*cmd, cwd, env=None, timeout=600):
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc


def _clean_copy(dest: Path) -> Path:
    """The checkout's files as git sees them (committed or not, never ignored): what a clone holds."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, capture_output=True,
                            check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source, target = ROOT / name, dest / name
        if not source.exists() and not source.is_symlink():
            continue  # deleted in the work tree, not yet committed
        target.parent.mkdir(parents=True, exist_ok=True)
        if source.is_symlink():
            target.symlink_to(os.readlink(source))
        else:
            shutil.copy2(source, target)
    return dest


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    src = _clean_copy(base / "src")  # as a fresh clone: a stale build/ of the checkout would ship old modules
    _sh(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", base / "dist", src, cwd=base)
    (wheel,) = (base / "dist").glob("nsbench-*.whl")
    venv = base / "venv"
    _sh(sys.executable, "-m", "venv", venv, cwd=base)
    py = venv / "bin" / "python"
    if os.environ.get("NSBENCH_WHEEL_FULL_INSTALL") == "1":
        _sh(py, "-m", "pip", "install", "-q", "torch==2.13.0", cwd=base, timeout=1800)
        _sh(py, "-m", "pip", "install", "-q", wheel, cwd=base, timeout=1800)
    else:
        site = _sh(py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=base).stdout.strip()
        Path(site, "_nsbench_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
        _sh(py, "-m", "pip", "install", "-q", "--no-deps", wheel, cwd=base)
    work = base / "work"  # an empty folder, far from the repository
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{venv / 'bin'}:{env['PATH']}"
    return venv / "bin", work, env


def test_the_wheel_holds_configs_sweeps_and_reference_data_and_no_top_level_analysis(installed):
    bin_, work, env = installed
    code = ("import nsbench, nsbench.analysis.data as d, nsbench.config.store as s, importlib.util; "
            "print(nsbench.__file__); print(s.CONF_DIR); print(d.REFERENCE); "
            "print(importlib.util.find_spec('analysis') is None)")
    out = _sh(bin_ / "python", "-c", code, cwd=work, env=env).stdout.split()
    assert "site-packages" in out[0] and str(ROOT) not in out[0]
    assert Path(out[1], "config.yaml").exists() and Path(out[1], "sweep", "sparsity.yaml").exists()
    assert Path(out[2], "curves.csv.gz").exists() and out[3] == "True"


def _clone_modules() -> set[str]:
    """Every module and package of the clone, by its name in the wheel (analysis/ ships as nsbench.analysis)."""
    def name(path: Path, prefix: str = "") -> str:
        parts = path.relative_to(ROOT).with_suffix("").parts
        return prefix + ".".join(parts[:-1] if parts[-1] == "__init__" else parts)

    found = {name(p) for p in (ROOT / "nsbench").rglob("*.py")}
    found |= {name(p, "nsbench.") for p in (ROOT / "analysis").rglob("*.py")}
    found |= {name(p) for p in (ROOT / "hydra_plugins").glob("*/*.py")}
    return found


def test_the_wheel_holds_and_imports_every_package_and_a_tracker_runs_from_it(installed):
    """The packages are found, not listed (setup.py): a hand-written list once left nsbench.run.trackers
    out, and tracker=... failed from the wheel."""
    bin_, work, env = installed
    code = ("import importlib, pkgutil, nsbench, hydra_plugins\n"
            "names = ['nsbench'] + [m.name for m in pkgutil.walk_packages(nsbench.__path__, 'nsbench.')]\n"
            "plugins = [m.name for m in pkgutil.iter_modules(hydra_plugins.__path__, 'hydra_plugins.')\n"
            "           if m.name.startswith('hydra_plugins.nsbench')]\n"
            "names += plugins + [m.name for p in plugins for m in pkgutil.iter_modules(\n"
            "    importlib.import_module(p).__path__, p + '.')]\n"
            "for n in names:\n"
            "    if importlib.util.find_spec(n).submodule_search_locations is not None:\n"
            "        assert 'site-packages' in importlib.import_module(n).__file__, n\n"
            "print(' '.join(names))")
    # every module of the clone, and no other (a stale build/ once shipped the old flat modules)
    assert set(_sh(bin_ / "python", "-c", code, cwd=work, env=env).stdout.split()) == _clone_modules()
    pytest.importorskip("tensorboard")
    _sh(bin_ / "nsbench", "budget=smoke", "rerun=off", "quiet=true", "tracker=[tensorboard]", "hydra.run.dir=results/tb",
        cwd=work, env=env)
    assert list((work / "results/tb").rglob("events.out.tfevents.*"))


def test_run_sweep_and_figure_from_an_empty_folder(installed):
    bin_, work, env = installed
    _sh(bin_ / "nsbench", "budget=smoke", "rerun=off", "hydra.run.dir=results/one", cwd=work, env=env)
    assert json.loads((work / "results/one/run.json").read_text())["status"] == "complete"
    _sh(bin_ / "nsbench", "+sweep=sparsity", "budget=smoke", "rerun=off", "quiet=true", "env=hopper",
        "method=ns_ae", cwd=work, env=env)
    summary = pd.read_csv(work / "results/sweeps/sparsity/smoke/summary.csv")
    assert len(summary) == 9 and (summary["status"] == "complete").all()
    for sweep in ("seq_length", "archive_size"):
        _sh(bin_ / "nsbench", f"+sweep={sweep}", "budget=smoke", "rerun=off", "quiet=true", "method=ns_knn,ns_ae",
            cwd=work, env=env)
    _sh(bin_ / "nsbench-analysis", "fig5", "--budget", "smoke", cwd=work, env=env)
    assert (work / "results/figures/fig5.png").stat().st_size > 0


def test_a_users_own_config_folder_adds_a_task_without_touching_the_package(installed):
    bin_, work, env = installed
    mine = work / "myconf" / "env"
    mine.mkdir(parents=True)
    (mine / "short_pendulum.yaml").write_text(
        "name: short_pendulum\ngym_id: InvertedPendulum-v5\nmax_episode_steps: 50\nbc: joint_positions\n"
        "trace: pole_tip_xz\ntrace_args: {pole_lengths: [0.6]}\nkwargs: {}\npaper_generations: 10\n"
        "early_stop_return: null\n")
    _sh(bin_ / "nsbench", "--config-dir", work / "myconf", "env=short_pendulum", "budget=smoke", "rerun=off",
        "behavior.length=10", "hydra.run.dir=results/mine", cwd=work, env=env)
    import yaml

    cfg = yaml.safe_load((work / "results/mine/.hydra/config.yaml").read_text())
    assert cfg["env"]["name"] == "short_pendulum" and cfg["env"]["paper_generations"] == 10
    assert json.loads((work / "results/mine/run.json").read_text())["status"] == "complete"
