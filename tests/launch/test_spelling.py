"""A misspelt key or group option on the command line: one line naming it and the nearest right
ones, exit 2, before Hydra composes (nsbench/launch/spelling.py)."""

import subprocess
import sys

import pytest

from nsbench.launch.spelling import misspelt
from tests.helpers import ROOT


@pytest.mark.parametrize("arg,line", [
    ("es.sigm=0.1", "es.sigm=0.1: not a key of es; did you mean es.sigma?"),
    ("sed=3", "sed=3: not a key of the config; did you mean seed?"),
    ("evaluation.episods=3", "evaluation.episods=3: not a key of evaluation; did you mean evaluation.episodes?"),
    ("novelty.kk=3", "novelty.kk=3: not a key of novelty; did you mean novelty.k?"),
    ("rerun=sav", "rerun=sav: sav is not an option of rerun (options: connect, off, save, serve, spawn); "
                  "did you mean rerun=save?"),
    ("zzz=1", "zzz=1: not a key of the config; the keys: docs/manual/config.md"),
])
def test_a_misspelt_key_or_option_is_named_with_what_it_may_have_meant(arg, line):
    assert misspelt(["budget=smoke", arg]) == line


@pytest.mark.parametrize("argv", [
    ["es.sigma=0.1", "env=hopper,half_cheetah", "seed=range(3)", "method=nsr_ae", "novelty.k=5"],
    ["+es.extra=1", "~plot", "++seed=2", "hydra.run.dir=x", "tracker=[tensorboard]", "--plan", "-m"],
    ["--config-name", "other", "es.anything=1"],  # another primary config: its keys are not nsbench's
    ["env=${oc.env:TASK}", "kernels=native", "budget.sweeps=methods"],
])
def test_right_keys_and_what_is_checked_elsewhere_pass(argv):
    assert misspelt(argv) is None


def test_the_command_line_says_it_in_one_line_and_runs_nothing(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "nsbench", "budget=smoke", "es.sigm=0.1", f"hydra.run.dir={tmp_path / 'r'}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "nsbench: error: es.sigm=0.1: not a key of es; did you mean es.sigma?"
    assert not (tmp_path / "r").exists()


def test_a_config_folder_of_ones_own_adds_its_options_and_keeps_the_check(tmp_path):
    """--config-dir: the folder's methods are options beside conf/'s; a misspelt key is still named
    (the README's own-method example runs with --config-dir)."""
    (tmp_path / "method").mkdir()
    (tmp_path / "method" / "ns_half.yaml").write_text("# @package _global_\nmethod:\n  name: ns_half\n")
    for flag in (["--config-dir", str(tmp_path)], [f"--config-dir={tmp_path}"], ["-cd", str(tmp_path)]):
        assert misspelt([*flag, "method=ns_half", "budget=smoke"]) is None
        assert misspelt([*flag, "method=ns_half", "es.sigm=0.1"]) == "es.sigm=0.1: not a key of es; did you mean es.sigma?"
        assert misspelt([*flag, "method=ns_hal"]).startswith("method=ns_hal: ns_hal is not an option of method")
