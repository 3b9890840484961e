"""Before Hydra makes a run's or a sweep's folder: one line, exit 2, if it cannot be made or
written (a regular file in its path, no permission), instead of Hydra's pathlib traceback, or if
launcher=slurm asks for resources no node has; then what a relaunch must not do
(nsbench/launch/relaunch.py).

A Hydra callback (conf/config.yaml, hydra.callbacks); Hydra resolves `${now:...}` once, so the
folder checked is the folder Hydra then uses.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from nsbench.launch import relaunch


def check_writable(key: str, folder: str) -> None:
    path = Path(folder)
    try:
        path.mkdir(parents=True, exist_ok=True)
        if not os.access(path, os.W_OK | os.X_OK):
            raise PermissionError(13, "Permission denied")
    except OSError as exc:
        print(f"nsbench: error: {key}={folder}: cannot create or write the folder ({exc.strerror}); "
              "choose another with " + key + "=...", file=sys.stderr)
        sys.exit(2)


def check_cluster(config: DictConfig) -> None:
    """launcher=slurm: resources no node of the partition has (a job that would wait PENDING for
    ever), refused before anything is written or submitted."""
    launcher = config.hydra.get("launcher") or {}
    if "Slurm" not in str(launcher.get("_target_", "")):
        return
    from hydra_plugins.nsbench_slurm_launcher import cluster

    problem = cluster.misfit(int(launcher.get("cpus_per_task") or 1), launcher.get("mem_gb"), launcher.get("partition"))
    if problem:
        print(f"nsbench: error: {problem}; nothing was submitted", file=sys.stderr)
        sys.exit(2)


class FolderCheck(Callback):
    def on_run_start(self, config: DictConfig, **kwargs) -> None:
        check_writable("hydra.run.dir", str(config.hydra.run.dir))
        relaunch.check_run(config)

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        relaunch.check_budget(config)
        check_cluster(config)
        check_writable("hydra.sweep.dir", str(config.hydra.sweep.dir))
        relaunch.check_sweep(config)
