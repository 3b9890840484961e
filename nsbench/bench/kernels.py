"""What pinned kernels cost (nsbench/core/kernels.py): whole generations of the same run under
kernels=pinned and kernels=native, side by side in one bench, each policy in processes of its own
(a process's kernels are chosen when numpy and torch load), alternated so drift hits both."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys

# One run in a fresh process under the policy on its command line; prints its generation seconds.
RUN = """
import json, sys, tempfile
import nsbench
from nsbench.core.kernels import apply
apply(sys.argv[1])
import pandas as pd
from nsbench.config.store import compose_config
from nsbench.run.runner import run

cfg = compose_config(["env=half_cheetah", f"method={sys.argv[2]}", "budget=paper", "quiet=true", "plot=false",
                      "rerun=off", f"workers={sys.argv[3]}", f"generations={sys.argv[4]}", "checkpoint_every=0",
                      f"kernels={sys.argv[1]}", *sys.argv[5:]])
with tempfile.TemporaryDirectory() as d:
    info = run(cfg, d)
    seconds = pd.read_csv(f"{d}/metrics.csv")["generation_seconds"].tolist()
print(json.dumps({"kernels": info["kernels"], "generation_seconds": seconds}))
"""


def _one(policy: str, method: str, workers: int, generations: int, overrides=()) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NSBENCH_KERNELS"}
    out = subprocess.run([sys.executable, "-c", RUN, policy, method, str(workers), str(generations), *overrides],
                         env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_kernels(methods=("nsr_ae", "ns_knn"), workers=2, generations=12, rounds=3, overrides=()) -> list[dict]:
    """Per method: the median whole-generation seconds (generation 0, the workers' set-up, left
    out) of `rounds` runs under each policy, alternated, and pinned/native. overrides: config
    overrides for every run (the tests' tiny ones)."""
    rows = []
    for method in methods:
        times = {"pinned": [], "native": []}
        found = {}
        for r in range(rounds):
            for policy in (("pinned", "native") if r % 2 == 0 else ("native", "pinned")):
                one = _one(policy, method, workers, generations, overrides)
                times[policy].extend(one["generation_seconds"][1:])
                found[policy] = one["kernels"]
        pinned, native = statistics.median(times["pinned"]), statistics.median(times["native"])
        rows.append({"method": method, "generations": generations, "rounds": rounds, "workers": workers,
                     "pinned_s": pinned, "native_s": native, "pinned_over_native": pinned / native,
                     "pinned_kernels": found["pinned"], "native_kernels": found["native"]})
    return rows
