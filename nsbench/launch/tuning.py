"""Equal tuning budgets, after the trials (make tune): each method's studies read back, and its best
configuration re-run on the evaluation seeds, which no trial used (make tuned).

  python -m nsbench.launch.tuning tuned --budget quick --env hopper [--seeds 0,1,2,3,4] [-- launcher=local ...]
  python -m nsbench.launch.tuning best --budget quick --env hopper

A study is results/sweeps/tune/<budget>/<env>/<method>/optuna.db (conf/tune/<method>.yaml); the
evaluation runs go to results/sweeps/tuned/<budget>/<env>/<method>/, one folder per seed.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pandas as pd

from nsbench.results.studies import STUDY_FILE, finished, study_record, trial_seed, trials_table

METHODS = ("es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae")


def study_dir(root: Path, budget: str, env: str, method: str) -> Path:
    return Path(root) / "sweeps" / "tune" / budget / env / method


def trials(sweep_dir: Path) -> pd.DataFrame:
    """One row per finished trial, in order: its number, value, the best so far, and its parameters."""
    return trials_table(study_record(sweep_dir))


def best_overrides(sweep_dir: Path) -> list[str]:
    """The best finished trial's parameters as Hydra overrides (the first of equal values)."""
    done = finished(sweep_dir)
    if not done:
        raise ValueError(f"{sweep_dir}: the study has no finished trial (make tune first)")
    best = max(done, key=lambda t: t.value)  # max keeps the first of equal values
    return [f"{k}={v}" for k, v in best.params.items()]


def check_seeds(found: dict, seeds: str, extra: list[str]) -> None:
    """Evaluation seeds are ones no trial ran on: a seed= among the overrides, or a --seeds naming a
    study's tuning seed, is refused before anything runs."""
    if any(o.lstrip("+~").partition("=")[0] == "seed" for o in extra):
        raise ValueError(f"{next(o for o in extra if o.lstrip('+~').startswith('seed='))}: give the evaluation "
                         "seeds with --seeds (default 0,1,2,3,4)")
    try:
        wanted = {int(s) for s in seeds.split(",")}
    except ValueError:
        raise ValueError(f"--seeds {seeds}: a comma-separated list of integers, e.g. 0,1,2,3,4") from None
    for method, d in found.items():
        if trial_seed(d) in wanted:
            raise ValueError(f"--seeds {seeds}: {method}'s trials ran on seed {trial_seed(d)}; evaluate on "
                             "seeds no trial used")


def tuned(root: Path, budget: str, env: str, seeds: str, extra: list[str]) -> int:
    """Each tuned method's best configuration on the evaluation seeds; every method must have
    been tuned with the same number of finished trials, or nothing runs."""
    found = {m: study_dir(root, budget, env, m) for m in METHODS if (study_dir(root, budget, env, m) / STUDY_FILE).exists()}
    if not found:
        raise ValueError(f"no study under {Path(root) / 'sweeps' / 'tune' / budget / env} (make tune first)")
    check_seeds(found, seeds, extra)
    counts = {m: len(trials(d)) for m, d in found.items()}
    if len(set(counts.values())) > 1:
        raise ValueError("unequal tuning budgets: " + ", ".join(f"{m} {n} trials" for m, n in counts.items())
                         + " (relaunch make tune with the same TRIALS for each)")
    for method, d in found.items():
        best = best_overrides(d)
        out = Path(root) / "sweeps" / "tuned" / budget / env / method
        cmd = [sys.executable, "-m", "nsbench", "-m", f"method={method}", f"env={env}", f"budget={budget}",
               f"seed={seeds}", *best, *extra, f"hydra.sweep.dir={out}"]
        print(f"tuned: {method} ({counts[method]} trials): {' '.join(best)} on seeds {seeds}", flush=True)
        code = subprocess.call(cmd)
        if code:
            return code
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m nsbench.launch.tuning", description=__doc__.split("\n\n")[0])
    p.add_argument("what", choices=("tuned", "best"))
    p.add_argument("--root", default="results")
    p.add_argument("--budget", default="quick")
    p.add_argument("--env", required=True)
    p.add_argument("--seeds", default="0,1,2,3,4", help="evaluation seeds (the trials ran on 1000)")
    p.add_argument("overrides", nargs="*", help="passed to every evaluation run (e.g. launcher=local rerun=off)")
    a = p.parse_intermixed_args(argv)
    try:
        if a.what == "best":
            for m in METHODS:
                d = study_dir(Path(a.root), a.budget, a.env, m)
                if (d / STUDY_FILE).exists():
                    t = trials(d)
                    print(f"{m}: {len(t)} trials, best {t['value'].max():.1f}: {' '.join(best_overrides(d))}")
            return 0
        return tuned(Path(a.root), a.budget, a.env, a.seeds, a.overrides)
    except ValueError as exc:
        print(f"nsbench.launch.tuning: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
