"""launcher=fleet on the CPU: the same runs stepped together (fleet.run_fleet) against one after
another (what launcher=basic does, runner.run in one process), alternated, medians. The
fleet must be no slower (ratio <= 1.05): it saves nothing on the physics, but must not lose."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path


def _configs(runs: int, generations: int, workers: int) -> list[dict]:
    from nsbench.config.store import compose_config

    methods = ("es", "nsr_knn", "ns_ae", "nsr_ae")
    return [compose_config(["env=half_cheetah", f"method={methods[i % len(methods)]}", f"seed={i}", "budget=paper",
                            "rerun=off", "quiet=true", "plot=false", f"generations={generations}",
                            f"workers={workers}", "checkpoint_every=0"]) for i in range(runs)]


def bench_fleet(runs: int = 4, generations: int = 3, workers: int = 2, repeats: int = 3) -> dict:
    from nsbench.run.fleet import FleetJob, run_fleet
    from nsbench.run.runner import run

    cfgs = _configs(runs, generations, workers)
    basic, fleet = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            for i, cfg in enumerate(cfgs):
                run(cfg, Path(tmp) / f"basic{i}")
            basic.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            run_fleet([FleetJob(cfg, Path(tmp) / f"fleet{i}") for i, cfg in enumerate(cfgs)])
            fleet.append(time.perf_counter() - t0)
    b, f = statistics.median(basic), statistics.median(fleet)
    return {"runs": runs, "generations": generations, "workers": workers, "task": "half_cheetah",
            "basic_s": b, "fleet_s": f, "fleet_over_basic": f / b}
