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

from nsbench.config import ConfigError
from nsbench.config.store import CONF_DIR
from nsbench.envs.parallel import WorkerLost
from nsbench.lock import RunLocked
from nsbench.runner import OtherConfigRun, run
from nsbench.stopping import Interrupted

# launcher=fleet and hydra/sweeper=nsbench_optuna: registered here because Hydra's plugin scan does not see packages of an
# editable install under the hydra_plugins namespace (a wheel's it sees; registering twice is a no-op)
from hydra_plugins.nsbench_fleet_launcher.fleet_launcher import FleetLauncher  # noqa: E402
from hydra_plugins.nsbench_optuna_sweeper.optuna_sweeper import OptunaSweeper  # noqa: E402  (optuna: lazily)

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
        sys.exit(128 + exc.signum)
    except KeyboardInterrupt:
        print(f"nsbench: interrupted at once; the same command resumes from the last checkpoint ({run_dir})",
              file=sys.stderr)
        sys.exit(130)
    except WorkerLost as exc:
        (run_dir / "error.txt").write_text(traceback.format_exc())
        print(f"nsbench: error: {exc}; resume from the last checkpoint with: python -m nsbench "
              f"{' '.join(sys.argv[1:])}", file=sys.stderr)
        if multirun:
            return None
        sys.exit(1)
    except Exception as exc:
        (run_dir / "error.txt").write_text(traceback.format_exc())
        if multirun:  # one failing grid point must not stop the sweep; run.json says failed
            log.error(f"{label}FAILED {run_dir}: {type(exc).__name__}: {exc}")
            return None
        print(f"nsbench: error: {type(exc).__name__}: {exc} (traceback in {run_dir / 'error.txt'})", file=sys.stderr)
        sys.exit(1)
