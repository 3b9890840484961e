"""The same smoke sweep through Hydra's launchers gives the same metrics as a sequential run."""

import importlib.util

import pandas as pd
import pytest

from nsbench import results
from nsbench.metrics import TIMING
from tests.helpers import run_cli


def sweep(tmp_path, launcher):
    d = tmp_path / launcher
    run_cli("-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,nsr_knn", "seed=0,1",
            f"launcher={launcher}", f"hydra.sweep.dir={d}")
    df = results.load(d).drop(columns=list(TIMING))
    df["point"] = df["run_dir"].str.rsplit("/", n=1).str[-1]
    return df.drop(columns=["run_dir"]).sort_values(["point", "generation"]).reset_index(drop=True)


@pytest.mark.parametrize("launcher,module", [
    ("local", "hydra_plugins.hydra_joblib_launcher"),
    ("submitit_local", "hydra_plugins.hydra_submitit_launcher"),
    ("ray", "hydra_plugins.hydra_ray_launcher"),
])
def test_launcher_matches_sequential(tmp_path, launcher, module):
    if importlib.util.find_spec(module.split(".")[0]) is None or importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} not installed (pip install -e '.[{ {'local': 'local', 'submitit_local': 'slurm', 'ray': 'ray'}[launcher] }]')")
    base = sweep(tmp_path, "basic")
    other = sweep(tmp_path, launcher)
    assert len(base) == 4 * 3 and other["status"].eq("complete").all()
    how = ["hydra.launcher", "workers"]  # how the jobs ran (a launcher pins one worker per job), not what
    pd.testing.assert_frame_equal(base.drop(columns=how, errors="ignore"), other.drop(columns=how, errors="ignore"),
                                  check_like=True)
