"""`hydra/sweeper=nsbench_optuna`: tune a method with Optuna's ask/tell API, every trial one nsbench
run launched through the configured Hydra launcher (local cores, fleet, SLURM), its objective the
run's final performance.

Why not hydra-optuna-sweeper: its 1.3.0 pins optuna<3, and optuna 2.10's SQLite storage fails
under SQLAlchemy 2 (which MLflow 3 needs), so its studies cannot resume here. This plugin keeps
the study in SQLite in the sweep folder:
- a relaunch continues it: finished trials are kept, and a trial left running by a crash or
  Ctrl-C is asked again with the same parameters, so its run folder (named by them) resumes from
  its checkpoint: no trial repeated, none lost;
- the TPE sampler is seeded afresh before each ask with (seed, trial number; a trial asked again
  after a crash takes its old number's place), so what it proposes depends on the study's history
  alone, and a resumed study proposes what an unbroken one would;
- a study continues only under the config its trials ran with (the identity of the composed
  config before the tuned keys: generations, task, budget...); launcher and output keys may change.

TPE draws its first `startup_trials` (Optuna's n_startup_trials, default 10) at random before it
models the objective: a 12-trial study is mostly random search. Trial i draws from the same seed
in every method's study, so the methods' first trials share their ES parameters (common random
numbers).

(No `from __future__ import annotations`: Hydra's plugin scan imports this module under a name
sys.modules lacks, where dataclasses cannot resolve string annotations.)
"""

import json
import logging
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, List, Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from nsbench.results.run_folder import RUN_FILE
from nsbench.results.studies import STUDY_FILE  # where nsbench.results.studies reads the study back

log = logging.getLogger("nsbench")
KINDS = ("float", "int", "categorical")


@dataclass
class OptunaSweeperConf:
    _target_: str = "hydra_plugins.nsbench_optuna_sweeper.optuna_sweeper.OptunaSweeper"
    trials: int = 20        # finished trials the study runs to (failed ones do not count)
    batch: int = 2          # trials asked and launched together (the launcher runs them in parallel)
    seed: int = 0           # the TPE sampler's seed
    startup_trials: int = 10  # TPE's random trials before it models the objective (Optuna's n_startup_trials)
    max_failures: int = 5   # trials whose run failed (no finite final performance) before the study stops
    space: dict = field(default_factory=dict)  # key -> {type: float|int|categorical, low, high, log, step, choices}


ConfigStore.instance().store(group="hydra/sweeper", name="nsbench_optuna", node=OptunaSweeperConf, provider="nsbench")


def check_space(space: dict) -> None:
    """One line naming the key and what is allowed, before any run starts."""
    if not space:
        raise ValueError("hydra.sweeper.space is empty: name at least one key to tune (conf/tune/*.yaml)")
    for key, spec in space.items():
        kind = spec.get("type")
        if kind not in KINDS:
            raise ValueError(f"hydra.sweeper.space.{key}.type={kind!r}: allowed are {', '.join(KINDS)}")
        if kind == "categorical":
            if not spec.get("choices"):
                raise ValueError(f"hydra.sweeper.space.{key}.choices: a categorical key needs a non-empty list")
        elif not ("low" in spec and "high" in spec and spec["low"] < spec["high"]):
            raise ValueError(f"hydra.sweeper.space.{key}: low={spec.get('low')!r}, high={spec.get('high')!r}: "
                             "a float or int key needs low < high")
        elif spec.get("log") and spec["low"] <= 0:
            raise ValueError(f"hydra.sweeper.space.{key}.low={spec['low']!r}: a log-scaled key needs low > 0")


def suggest(trial, key: str, spec: dict):
    kind = spec["type"]
    if kind == "categorical":
        return trial.suggest_categorical(key, list(spec["choices"]))
    if kind == "int":
        return trial.suggest_int(key, int(spec["low"]), int(spec["high"]), log=bool(spec.get("log")),
                                 step=int(spec.get("step") or 1))
    return trial.suggest_float(key, float(spec["low"]), float(spec["high"]), log=bool(spec.get("log")),
                               step=spec.get("step"))


def override(key: str, value) -> str:
    """A Hydra override for a suggested value (lists, e.g. a hidden layout, as Hydra writes them)."""
    if isinstance(value, (list, tuple)):
        return f"{key}=[{','.join(map(str, value))}]"
    return f"{key}={value}"


def objective(ret) -> float | None:
    """The run's final performance: its return value (run.json's fields), or its run.json."""
    info = None
    try:
        info = ret.return_value
    except Exception:  # a job that raised: no value
        info = None
    if not isinstance(info, dict) and getattr(ret, "working_dir", None):
        p = Path(ret.working_dir) / RUN_FILE
        info = json.loads(p.read_text()) if p.exists() else None
    value = info.get("final_performance") if isinstance(info, dict) and info.get("status") == "complete" else None
    return float(value) if value is not None and math.isfinite(value) else None


def open_study(sweep_dir: Path, seed: int, startup_trials: int = 10):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sweep_dir.mkdir(parents=True, exist_ok=True)
    return optuna.create_study(storage=f"sqlite:///{sweep_dir / STUDY_FILE}", study_name="tune",
                               direction="maximize", load_if_exists=True,
                               sampler=optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup_trials))


def sampler_index(study) -> int:
    """The next trial's place in the study's history: its number, less the trials that a crash
    left running (each was asked again, as a trial carrying `resumes`), so a resumed study seeds
    its sampler as an unbroken one would."""
    trials = study.get_trials(deepcopy=False)
    return len(trials) - sum("resumes" in t.user_attrs for t in trials)


def base_identity(config: DictConfig) -> str:
    """The identity hash (nsbench.config.identity) of the config every trial starts from: what a
    trial computes, less the tuned keys' values. Launcher, output and Hydra keys are not in it."""
    from nsbench.config.identity import config_hash

    plain = OmegaConf.to_container(config, resolve=False)
    plain.pop("hydra", None)  # Hydra's node resolves only inside a job; nsbench's keys do not read it
    return config_hash(OmegaConf.to_container(OmegaConf.create(plain), resolve=True))


def check_same_config(study, sweep_dir: Path, config: DictConfig, fixed: list[str]) -> None:
    """A study continues only with the config its trials ran with: one line naming both launches'
    overrides otherwise. A study written before the check was kept is judged by the multirun.yaml
    of its last launch."""
    mine = base_identity(config)
    before, said = study.user_attrs.get("base_identity"), study.user_attrs.get("overrides")
    if before is None and study.get_trials(deepcopy=False) and (sweep_dir / "multirun.yaml").exists():
        last = OmegaConf.load(sweep_dir / "multirun.yaml")
        before, said = base_identity(last), list(last.hydra.overrides.task)
    if before is not None and before != mine:
        raise AnotherConfig(f"{sweep_dir}: its trials ran with the overrides {' '.join(said or [])!r}, this launch "
                         f"has {' '.join(fixed)!r}, which change what a trial computes; relaunch with "
                         "the study's overrides, or give a new hydra.sweep.dir")
    study.set_user_attr("base_identity", mine)
    study.set_user_attr("overrides", fixed)


class TooManyFailures(RuntimeError):
    pass


class AnotherConfig(ValueError):
    """A study relaunched under a config that changes what its trials compute."""


class OptunaSweeper(Sweeper):
    def __init__(self, trials: int = 20, batch: int = 2, seed: int = 0, max_failures: int = 5,
                 space: dict | None = None, startup_trials: int = 10):
        self.trials, self.batch, self.seed, self.max_failures = int(trials), int(batch), int(seed), int(max_failures)
        self.startup_trials = int(startup_trials)
        self.space = OmegaConf.to_container(space, resolve=True) if isinstance(space, DictConfig) else dict(space or {})

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.hydra_context, self.config = hydra_context, config
        self.launcher = Plugins.instance().instantiate_launcher(hydra_context=hydra_context,
                                                                task_function=task_function, config=config)

    def _fixed(self, arguments: List[str]) -> list[str]:
        """The command line's overrides, passed to every trial; a swept one (a,b) is refused."""
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        fixed = []
        for o in parser.parse_overrides(arguments):
            if o.is_sweep_override():
                raise ValueError(f"{o.input_line}: the tuning sweeper takes one value per key; the keys it "
                                 "tunes are hydra.sweeper.space's")
            fixed.append(o.input_line)
        return fixed

    def sweep(self, arguments: List[str]) -> Any:
        try:
            check_space(self.space)
            fixed = self._fixed(arguments)
        except ValueError as exc:  # before any run: one line, exit 2, as nsbench's config errors
            sweep_dir = Path(str(self.config.hydra.sweep.dir))
            if sweep_dir.is_dir() and not any(sweep_dir.iterdir()):
                sweep_dir.rmdir()  # made by Hydra's callbacks; nothing that could pass for a result
            print(f"nsbench: error: {exc}", file=sys.stderr)
            sys.exit(2)
        try:
            return self._tune(fixed)
        except AnotherConfig as exc:  # nothing ran
            print(f"nsbench: error: {exc}", file=sys.stderr)
            sys.exit(2)
        except TooManyFailures as exc:
            print(f"nsbench: error: {exc}", file=sys.stderr)
            sys.exit(1)

    def _tune(self, fixed: list[str]) -> list:
        import optuna
        from optuna.trial import TrialState

        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        study = open_study(sweep_dir, self.seed, self.startup_trials)
        check_same_config(study, sweep_dir, self.config, fixed)
        OmegaConf.save(self.config, sweep_dir / "multirun.yaml")
        stale = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.RUNNING]
        for t in stale:  # left running by a crash: asked again with its parameters (its run resumes)
            study.tell(t.number, state=TrialState.FAIL)
            study.enqueue_trial(t.params, user_attrs={"resumes": t.number})
        if stale:
            log.info(f"tune: {len(stale)} trial(s) left running are asked again with the same parameters")
        returns: list[Sequence] = []
        job, failed = len(study.get_trials(deepcopy=False)), 0
        while True:
            done = sum(t.state == TrialState.COMPLETE for t in study.get_trials(deepcopy=False))
            if done >= self.trials:
                break
            if failed >= self.max_failures:
                raise TooManyFailures(f"tune: {failed} trials failed (hydra.sweeper.max_failures={self.max_failures}); "
                                   f"see their run folders under {sweep_dir}")
            asked = []
            for _ in range(min(self.batch, self.trials - done)):
                study.sampler = optuna.samplers.TPESampler(seed=self.seed + sampler_index(study),
                                                           n_startup_trials=self.startup_trials)
                asked.append(study.ask())
            batch = [fixed + [override(k, suggest(t, k, spec)) for k, spec in self.space.items()] for t in asked]
            self.validate_batch_is_legal(batch)
            results = self.launcher.launch(batch, initial_job_idx=job)
            job += len(batch)
            for trial, ret in zip(asked, results):
                value = objective(ret)
                if value is None:
                    study.tell(trial, state=TrialState.FAIL)
                    failed += 1
                    log.warning(f"tune: trial {trial.number} gave no finite final performance ({trial.params})")
                else:
                    study.tell(trial, value)
            returns.append(results)
            finished = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
            if finished:
                best = max(finished, key=lambda t: t.value)
                log.info(f"tune: {len(finished)}/{self.trials} trials; best {best.value:.1f} "
                         f"(trial {best.number}: {best.params})")
        return returns
