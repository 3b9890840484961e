import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run_cli(*overrides, cwd=None, check=True, timeout=600):
    """Run `python -m nsbench` as a user would; returns the CompletedProcess."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", HYDRA_FULL_ERROR="0")
    proc = subprocess.run([sys.executable, "-m", "nsbench", *overrides], cwd=cwd or ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}\nSTDOUT:\n{proc.stdout[-3000:]}\nSTDERR:\n{proc.stderr[-3000:]}")
    return proc


@pytest.fixture
def cli():
    return run_cli


def smoke_config(**over):
    """A composed smoke config as a plain dict, without the CLI (fast unit-level runs)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    overrides = ["budget=smoke", "rerun=off", "quiet=true"] + [f"{k}={v}" for k, v in over.items()]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    return OmegaConf.to_container(cfg, resolve=True)
