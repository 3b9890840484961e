"""The Hydra side of `launcher=slurm` (conf/launcher/slurm.yaml): hydra-submitit-launcher's
SlurmLauncher, which submits a sweep's grid points as the tasks of one job array, but no job for a
point whose run is complete: a relaunch of a finished sweep started a job per point, each spending
its start-up only to print "already complete". (Resources no node has are refused before the
sweep's folder is written: nsbench/launch/folders.py with cluster.py.)

Preemption and requeue are the runs' own (nsbench/run/stopping.py): SLURM's SIGTERM and
submitit's USR2 stop a run after its generation, checkpointed; a requeued job resumes it.
"""

import logging
from pathlib import Path
from typing import Sequence

from hydra.core.utils import JobReturn, JobStatus
from omegaconf import DictConfig, OmegaConf

try:
    from hydra_plugins.hydra_submitit_launcher.submitit_launcher import SlurmLauncher
except ImportError:  # the slurm extra is not installed: launcher=slurm says so (nsbench/__main__.py)
    SlurmLauncher = None

log = logging.getLogger("nsbench")


def complete_folder(config: DictConfig, overrides: Sequence[str]) -> Path | None:
    """The point's run folder if its run is complete and whole, else None (it must run). Only
    where folders are named by their overrides (conf/config.yaml's hydra.sweep.subdir)."""
    from nsbench.config.sweep_grid import DEFAULT_SUBDIR, dirname
    from nsbench.results import integrity
    from nsbench.results.run_folder import DamagedRun, read_run_json

    if OmegaConf.to_container(config.hydra.sweep, resolve=False).get("subdir") != DEFAULT_SUBDIR:
        return None
    od = config.hydra.job.config.override_dirname
    folder = Path(str(config.hydra.sweep.dir)) / dirname(list(overrides), list(od.exclude_keys), od.item_sep, od.kv_sep)
    try:
        info = read_run_json(folder)
    except DamagedRun:
        return None
    return folder if info and info["status"] == "complete" and integrity.damage(folder) is None else None


if SlurmLauncher is not None:

    class NsbenchSlurmLauncher(SlurmLauncher):
        def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
            done = [complete_folder(self.config, o) for o in job_overrides]
            todo = [o for o, folder in zip(job_overrides, done) if folder is None]
            if len(todo) < len(job_overrides):
                log.info(f"slurm: {len(job_overrides) - len(todo)} of {len(job_overrides)} grid points already "
                         f"complete: no job submitted for them; {len(todo)} submitted")
            submitted = iter(super().launch(todo, initial_job_idx) if todo else [])
            return [next(submitted) if folder is None else
                    JobReturn(overrides=list(o), status=JobStatus.COMPLETED, _return_value=None,
                              working_dir=str(folder), task_name=str(self.config.hydra.job.name))
                    for o, folder in zip(job_overrides, done)]
