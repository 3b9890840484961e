"""The Hydra side of `launcher=fleet`: compose every grid point's config and run folder as
Hydra's basic launcher does (the same folder names, the same .hydra/ files), then hand them all
to nsbench.run.fleet.run_fleet in this one process instead of running them one after another.

Everything about training is nsbench's (fleet.py, runner.py); this module only translates
between Hydra's jobs and nsbench's, and turns what went wrong into nsbench's exit codes.
"""

import copy
import logging
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, JobStatus, _save_config, configure_log, filter_overrides, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf, open_dict, read_write

log = logging.getLogger("nsbench")


@dataclass
class FleetLauncherConf:
    _target_: str = "hydra_plugins.nsbench_fleet_launcher.fleet_launcher.FleetLauncher"
    # torch threads of the stacked novelty step (nsbench.run.fleet.fleet_threads): null = the cores
    # on backend=mjx, else 1; e.g. hydra.launcher.threads=16
    threads: Optional[int] = None


ConfigStore.instance().store(group="hydra/launcher", name="nsbench_fleet", node=FleetLauncherConf,
                             provider="nsbench")


class FleetLauncher(Launcher):
    def __init__(self, threads: Optional[int] = None) -> None:
        self.threads = threads

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def _job(self, idx: int, overrides: Sequence[str]):
        """A grid point's config, its folder made and its .hydra/ files written, as run_job does."""
        from nsbench.run.fleet import FleetJob

        config = self.hydra_context.config_loader.load_sweep_config(self.config, list(overrides))
        with open_dict(config):
            config.hydra.job.id = idx
            config.hydra.job.num = idx
        HydraConfig.instance().set_config(config)
        out = os.path.join(str(config.hydra.sweep.dir), str(config.hydra.sweep.subdir))
        with read_write(config.hydra.runtime), open_dict(config.hydra.runtime):
            config.hydra.runtime.output_dir = os.path.abspath(out)
        HydraConfig.instance().set_config(config)
        task_cfg = copy.deepcopy(config)
        with read_write(task_cfg), open_dict(task_cfg):
            del task_cfg["hydra"]
        Path(out).mkdir(parents=True, exist_ok=True)
        if config.hydra.output_subdir is not None:
            hydra_out = Path(out) / str(config.hydra.output_subdir)
            _save_config(task_cfg, "config.yaml", hydra_out)
            _save_config(config.hydra, "hydra.yaml", hydra_out)
            _save_config(config.hydra.overrides.task, "overrides.yaml", hydra_out)
        plain = OmegaConf.to_container(task_cfg, resolve=True)
        job = FleetJob(plain, Path(out).resolve(), label=f"[{idx}] ")
        job.hydra = (config, task_cfg, list(overrides))
        return job

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from nsbench.config import ConfigError
        from nsbench.run.fleet import fleet_threads, run_fleet
        from nsbench.run.stopping import Interrupted

        try:  # before any grid point's folder is made
            fleet_threads([], self.threads)
        except ConfigError as exc:
            print(f"nsbench: error: {exc}", file=sys.stderr)
            sys.exit(2)
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        log.info(f"fleet launcher: {len(job_overrides)} jobs in this process")
        jobs = []
        for i, overrides in enumerate(job_overrides):
            log.info(f"\t#{initial_job_idx + i} : {' '.join(filter_overrides(overrides))}")
            jobs.append(self._job(initial_job_idx + i, overrides))
        returns = {}

        def done(job):
            config, task_cfg, overrides = job.hydra
            ret = JobReturn(overrides=overrides, cfg=task_cfg, hydra_cfg=config, working_dir=os.getcwd(),
                            task_name=config.hydra.job.name)
            # as cli.main in a sweep: a failed point is logged and in its run.json, and the sweep goes on
            ret.status = JobStatus.COMPLETED
            ret.return_value = job.result if isinstance(job.result, dict) else None
            returns[id(job)] = ret
            HydraConfig.instance().set_config(config)
            self.hydra_context.callbacks.on_job_end(config=config, job_return=ret)

        try:
            run_fleet(jobs, on_done=done, threads=self.threads)
        except ConfigError as exc:
            print(f"nsbench: error: {exc}", file=sys.stderr)
            sys.exit(2)
        except Interrupted as exc:
            print(f"nsbench: interrupted: {exc.args[0].split(' after')[0]}; every run's checkpoint written, "
                  "the same command resumes the sweep", file=sys.stderr)
            sys.exit(128 + exc.signum)
        except KeyboardInterrupt:
            print("nsbench: interrupted at once; the same command resumes the sweep from the last checkpoints",
                  file=sys.stderr)
            sys.exit(130)
        except Exception as exc:
            print(f"nsbench: error: {type(exc).__name__}: {exc}", file=sys.stderr)
            sys.exit(1)
        return [returns[id(job)] for job in jobs]
