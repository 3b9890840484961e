"""The Hydra adapter: Hydra composes the config, the runner runs it; this module only turns
what went wrong into exit codes and one-line messages."""

from __future__ import annotations

import logging
import shutil
import sys
import traceback
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.plugins import Plugins
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

# launcher=fleet and hydra/sweeper=nsbench_optuna: registered here because Hydra's plugin scan does not see packages of an
# editable install under the hydra_plugins namespace (a wheel's it sees; registering twice is a no-op)
from hydra_plugins.nsbench_fleet_launcher.fleet_launcher import FleetLauncher  # noqa: E402
from hydra_plugins.nsbench_optuna_sweeper.optuna_sweeper import OptunaSweeper  # noqa: E402  (optuna: lazily)
from nsbench.config import ConfigError
from nsbench.config.store import CONF_DIR

Plugins.instance().register(FleetLauncher)
Plugins.instance().register(OptunaSweeper)

log = logging.getLogger("nsbench")
TASK_STARTED = False  # set once Hydra hands us a config: errors before that are config errors
EXIT_LOCKED = 75  # EX_TEMPFAIL: the folder is being run by another process; try again later


def _discard_empty_run_dir(run_dir: Path) -> None:
    """A run that failed validation leaves nothing that could pass for a result."""
    leftovers = {p.name for p in run_dir.iterdir()} if run_dir.exists() else set()
    if leftovers <= {".hydra", "main.log"}:
        shutil.rmtree(run_dir, ignore_errors=True)


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig):
    # the run's modules (torch, MuJoCo, pandas behind them) load only once there is a run:
    # `--help`, `--cfg` and a composition error never pay for them
    from nsbench.envs.parallel import WorkerLost
    from nsbench.run import provenance
    from nsbench.run.lock import RunLocked
    from nsbench.run.runner import OtherConfigRun, run
    from nsbench.run.stopping import Interrupted, pass_on

    provenance.mark_job_start()  # a run's start-up is measured from here (run.json's pieces)
    global TASK_STARTED
    TASK_STARTED = True
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    label = f"[{hc.job.num}] " if multirun else ""
    try:
        plain = OmegaConf.to_container(cfg, resolve=True)
        return run(plain, run_dir, label)
    except ConfigError as exc:
        _discard_empty_run_dir(run_dir)
        print(f"nsbench: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except RunLocked as exc:  # another launch runs this point: skip it, run the rest
        if multirun:
            log.warning(f"{label}skipped: {exc}")
            return None
        print(f"nsbench: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_LOCKED)
    except OtherConfigRun as exc:  # the folder's run is kept as it is: no error.txt beside it
        if multirun:
            log.error(f"{label}FAILED: {exc}")
            return None
        print(f"nsbench: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except Interrupted as exc:
        print(f"nsbench: interrupted: {exc} ({run_dir})", file=sys.stderr)
        pass_on(exc.signum)  # submitit's USR2: the job is requeued and resumes the run
        sys.exit(128 + exc.signum)
    except KeyboardInterrupt:
        print(f"nsbench: interrupted at once; the same command resumes from the last checkpoint ({run_dir})",
              file=sys.stderr)
        sys.exit(130)
    except WorkerLost as exc:
        _write_error(run_dir)
        print(f"nsbench: error: {exc}; resume from the last checkpoint with: python -m nsbench "
              f"{' '.join(sys.argv[1:])}", file=sys.stderr)
        if multirun:
            return None
        sys.exit(1)
    except Exception as exc:
        where = _write_error(run_dir)
        what = _storage(exc, run_dir) if isinstance(exc, OSError) else f"{type(exc).__name__}: {exc}"
        if multirun:  # one failing grid point must not stop the sweep; run.json says failed
            log.error(f"{label}FAILED {run_dir}: {what}")
            return None
        print(f"nsbench: error: {what} ({where})", file=sys.stderr)
        sys.exit(1)


def _write_error(run_dir: Path) -> str:
    """The traceback into error.txt, best effort (a full disk refuses it too): where it went."""
    from nsbench.results.run_folder import ERROR_FILE

    try:
        (run_dir / ERROR_FILE).write_text(traceback.format_exc())
        return f"traceback in {run_dir / ERROR_FILE}"
    except OSError as exc:
        return f"no traceback kept: {ERROR_FILE} could not be written ({exc.strerror})"


def _storage(exc: OSError, run_dir: Path) -> str:
    """A full disk, a quota, a read-only or failing disk: the file, what is intact, what to do."""
    from nsbench.run.checkpoint import CHECKPOINT_FILE, PREVIOUS_FILE

    kept = [n for n in (CHECKPOINT_FILE, PREVIOUS_FILE) if (run_dir / n).exists()]
    resume = (f"the last intact checkpoint is {run_dir / kept[0]}: free space (or fix the disk) and run the same "
              "command to resume from it") if kept else "no checkpoint was written yet: free space and run it again"
    return f"{exc.strerror or type(exc).__name__}: {exc.filename or run_dir}; {resume}"
