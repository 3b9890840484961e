"""At full size (make test-slow): issue 48's check as done by hand, and the README's number.

The default config, NS-AE and NS-kNN on HalfCheetah (n = 50, 1000-step episodes, two evaluation
workers, 5 generations) give the plain run's metrics bit for bit under every forced setting of
test_kernels.FORCED; the default run (100 generations) ends at the final performance the README
publishes. About 20 minutes on 2 cores."""

import json
import os
import re
import subprocess
import sys

import pandas as pd
import pytest

from nsbench.core.metrics import TIMING
from tests.core.test_kernels import FORCED, PINNABLE
from tests.helpers import ROOT

pytestmark = [pytest.mark.slow, PINNABLE]


def _run(tmp_path, name: str, *overrides, **env) -> pd.DataFrame:
    out = tmp_path / name
    proc = subprocess.run([sys.executable, "-m", "nsbench", "rerun=off", "plot=false", "quiet=true", *overrides,
                           f"hydra.run.dir={out}"], cwd=ROOT, env={**os.environ, "NSBENCH_KERNELS": "pinned", **env},
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert json.loads((out / "run.json").read_text())["kernels"]["policy"] == "pinned"
    return pd.read_csv(out / "metrics.csv").drop(columns=list(TIMING))


@pytest.mark.parametrize("method", ["nsr_ae", "ns_ae", "ns_knn"])
def test_full_size_runs_are_the_same_under_every_forced_setting(tmp_path, method):
    plain = _run(tmp_path, "plain", f"method={method}", "generations=5")
    for name, env in FORCED.items():
        other = _run(tmp_path, name.replace(" ", "_").replace("'", ""), f"method={method}", "generations=5", **env)
        pd.testing.assert_frame_equal(plain, other, obj=f"{method} under {name}")


def test_the_default_run_ends_where_the_readme_says(tmp_path):
    published = float(re.search(r"final performance (\d+\.\d)", (ROOT / "README.md").read_text()).group(1))
    proc = subprocess.run([sys.executable, "-m", "nsbench", "rerun=off", "plot=false", "quiet=true",
                           f"hydra.run.dir={tmp_path / 'default'}"], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert f"final performance {published:.1f}" in proc.stdout + proc.stderr
