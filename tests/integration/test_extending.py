"""Extending from a folder of one's own, with no file of the package touched: a method (an
existing novelty kind with another pressure rule) and a gymnasium task the paper never ran
(no paper_generations) from --config-dir run alone and through a sweep of the user's too."""

import json
import subprocess

import pandas as pd

from tests.helpers import ROOT, run_cli

METHOD = """# @package _global_
# kNN novelty with a fixed mix of reward and novelty: w = 0.5 throughout
defaults:
  - /novelty: knn
  - /pressure: novelty
method:
  name: ns_mine
pressure:
  initial: 0.5
"""
TASK = """name: walker
gym_id: Walker2d-v5
max_episode_steps: 1000
bc: forward_offset_xz
trace: root_xz
"""
SWEEP = """# @package _global_
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      method: es,ns_mine
      env: walker
      seed: 0
"""


def _package_state() -> str:
    return subprocess.run(["git", "status", "--porcelain", "--", "conf", "sweeps", "nsbench", "analysis"], cwd=ROOT,
                          capture_output=True, text=True).stdout


def _myconf(tmp_path):
    conf = tmp_path / "myconf"
    for rel, text in (("method/ns_mine.yaml", METHOD), ("env/walker.yaml", TASK), ("sweep/mine.yaml", SWEEP),
                      ("env/swimmer.yaml", TASK.replace("walker", "swimmer").replace("Walker2d", "Swimmer"))):
        (conf / rel).parent.mkdir(parents=True, exist_ok=True)
        (conf / rel).write_text(text)
    return conf


def test_a_method_and_a_task_of_ones_own_run_alone_and_in_a_sweep(tmp_path):
    conf, before = _myconf(tmp_path), _package_state()
    run_cli("--config-dir", str(conf), "method=ns_mine", "env=walker", "budget=smoke", "rerun=off",
            f"hydra.run.dir={tmp_path}/one")
    m = pd.read_csv(tmp_path / "one" / "metrics.csv")
    assert (m["w"] == 0.5).all() and m["novelty_mean"].notna().all()
    cfg = (tmp_path / "one" / ".hydra" / "config.yaml").read_text()
    assert "name: ns_mine" in cfg and "gym_id: Walker2d-v5" in cfg
    run_cli("-m", "--config-dir", str(conf), "+sweep=mine", "budget=smoke", "rerun=off", "quiet=true",
            f"hydra.sweep.dir={tmp_path}/sweep")
    runs = sorted(p.name for p in (tmp_path / "sweep").iterdir() if (p / "run.json").exists())
    assert runs == ["env=walker,method=es,seed=0", "env=walker,method=ns_mine,seed=0"]
    assert all(json.loads((tmp_path / "sweep" / r / "run.json").read_text())["status"] == "complete" for r in runs)
    assert _package_state() == before


def test_a_bc_that_does_not_fit_the_tasks_joints_is_one_line(tmp_path):
    conf = _myconf(tmp_path)
    proc = run_cli("--config-dir", str(conf), "env=swimmer", "budget=smoke", "rerun=off",
                   f"hydra.run.dir={tmp_path}/bad", check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nsbench: error: env.bc=forward_offset_xz: reads qpos[0] a slide")
    assert "slider2: a slide along y (Swimmer-v5)" in lines[0]
    assert not (tmp_path / "bad" / "run.json").exists()


def test_a_method_whose_pressure_weighs_novelty_without_a_scorer_is_one_line(tmp_path):
    conf = _myconf(tmp_path)
    (conf / "method" / "broken.yaml").write_text(METHOD.replace("  - /novelty: knn\n", "").replace("ns_mine", "broken"))
    proc = run_cli("--config-dir", str(conf), "method=broken", "budget=smoke", "rerun=off",
                   f"hydra.run.dir={tmp_path}/broken", check=False)
    assert proc.returncode == 2 and proc.stderr.strip().count("\n") == 0
    assert proc.stderr.startswith("nsbench: error: novelty=None: method broken's pressure weighs novelty")
