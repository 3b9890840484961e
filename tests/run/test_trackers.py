"""tracker=[tensorboard,mlflow,wandb]: each sink read back with its own library holds every
metric of metrics.csv at every generation; a resumed run has one value per step; a sweep is
one experiment / group; a missing library or an unreachable store is one line before training."""

import json
import math
import signal
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from nsbench.core.metrics import COLUMNS, TIMING
from nsbench.run.runner import run
from nsbench.run.stopping import Interrupted
from tests.helpers import ROOT, kill_after_checkpoint, run_cli, smoke_config

pytest.importorskip("mlflow")
pytest.importorskip("wandb")
pytest.importorskip("tensorboard")

ALL = "tracker=[tensorboard,mlflow,wandb]"


def tensorboard_values(run_dir) -> dict:
    """{metric: {step: value}} as TensorBoard reads the run's events (restarts purged)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run_dir / "tb"), size_guidance={"scalars": 0})
    acc.Reload()
    out = {}
    for tag in acc.Tags()["scalars"]:
        events = acc.Scalars(tag)
        out[tag] = {e.step: e.value for e in events}
        assert len(out[tag]) == len(events), f"{tag}: a step logged twice"
    return out


def mlflow_values(run_dir, experiment: str):
    """({metric: {step: value}}, the MLflow run) from the default store beside the sweeps."""
    from mlflow.tracking import MlflowClient

    from nsbench.run.trackers.mlflow_sink import default_uri

    client = MlflowClient(tracking_uri=default_uri(run_dir))
    experiment = client.get_experiment_by_name(experiment)
    runs = client.search_runs([experiment.experiment_id], filter_string=f"attributes.run_name = '{run_dir.name}'")
    assert len(runs) == 1, f"{len(runs)} MLflow runs named {run_dir.name}"
    out = {}
    for name in COLUMNS:
        history = client.get_metric_history(runs[0].info.run_id, name)
        out[name] = {m.step: m.value for m in history}
        assert len(out[name]) == len(history), f"{name}: a step logged twice"
    return out, runs[0]


def wandb_values(run_dir):
    """({metric: {step: value}}, run id) from the run's W&B transaction logs."""
    from nsbench.run.trackers import wandb_files

    run_id = json.loads((run_dir / "trackers.json").read_text())["sinks"]["wandb"]["run_id"]
    rows = wandb_files.history(run_dir / "wandb", run_id)
    steps = [r["_step"] for r in rows]
    assert len(steps) == len(set(steps)), "a step logged twice"
    return {name: {r["_step"]: r[name] for r in rows} for name in COLUMNS}, run_id


def same(a, b, float32=False) -> bool:
    a, b = float(a), float(b)
    if float32:
        a, b = float(np.float32(a)), float(np.float32(b))
    return (math.isnan(a) and math.isnan(b)) or a == b


def assert_equal_to_csv(got: dict, csv: pd.DataFrame, sink: str, columns=COLUMNS, float32=False):
    for name in columns:
        assert sorted(got[name]) == list(csv["generation"]), f"{sink}: {name} not at every generation"
        for g, want in zip(csv["generation"], csv[name]):
            assert same(got[name][g], want, float32), f"{sink}: {name} at generation {g}: {got[name][g]} != {want}"


def test_every_sink_holds_every_metric_of_metrics_csv_at_every_generation(tmp_path):
    run_dir = tmp_path / "results" / "runs" / "one"
    run_cli("env=inverted_pendulum", "budget=smoke", "rerun=save", "generations=4", ALL, f"hydra.run.dir={run_dir}")
    csv = pd.read_csv(run_dir / "metrics.csv")
    assert_equal_to_csv(tensorboard_values(run_dir), csv, "tensorboard", float32=True)  # TensorBoard keeps float32
    values, ml_run = mlflow_values(run_dir, "runs")
    assert_equal_to_csv(values, csv, "mlflow")
    assert ml_run.info.status == "FINISHED"
    info = json.loads((run_dir / "run.json").read_text())
    assert ml_run.data.tags["config_hash"] == info["config_hash"] and ml_run.data.tags["seed"] == "0"
    assert ml_run.data.params["es.population"] == "6" and ml_run.data.params["env.name"] == "inverted_pendulum"
    from mlflow.tracking import MlflowClient

    from nsbench.run.trackers.mlflow_sink import default_uri

    artifacts = {a.path for a in MlflowClient(default_uri(run_dir)).list_artifacts(ml_run.info.run_id)}
    assert {"learning_curve.png", "metrics.csv", "recording.rrd"} <= artifacts
    values, run_id = wandb_values(run_dir)
    assert_equal_to_csv(values, csv, "wandb")
    from nsbench.run.trackers import wandb_files

    assert wandb_files.exit_codes(run_dir / "wandb", run_id) == [0]


class StopAfter:
    """Interrupt the run after generation `g`, as a signal would (the checkpoint is older)."""

    def __init__(self, g):
        self.g = g

    def on_generation(self, record):
        if record.generation == self.g:
            raise Interrupted(signal.SIGTERM, record.generation)


class SameSecond:
    """The clock W&B names a process's folder by (to the second), stopped: a resume right after an
    interrupt lands in the same second, and W&B names its folder <...>-<id>-1."""

    def __getattr__(self, name):
        import time

        return getattr(time, name)

    def time(self):
        return 1_800_000_000.0


@pytest.mark.parametrize("same_second", [False, True], ids=["later", "same-second"])
def test_a_run_interrupted_and_resumed_has_one_value_per_step_in_each_sink(tmp_path, monkeypatch, same_second):
    if same_second:
        import wandb.sdk.wandb_init

        monkeypatch.setattr(wandb.sdk.wandb_init, "time", SameSecond())
    cfg = smoke_config(**{"env": "inverted_pendulum", "generations": 7, "checkpoint_every": 2,
                          "tracker": "[tensorboard,mlflow,wandb]"})
    run_dir = tmp_path / "results" / "runs" / "resumed"
    with pytest.raises(Interrupted):
        run(cfg, run_dir, extra_callbacks=[StopAfter(4)])  # logged 0-4; the checkpoint holds 0-3
    _, ml_run = mlflow_values(run_dir, "runs")
    assert ml_run.info.status == "KILLED"  # the interrupted run is marked as such
    run(cfg, run_dir)
    csv = pd.read_csv(run_dir / "metrics.csv")
    assert list(csv["generation"]) == list(range(7))
    steady = [c for c in COLUMNS if c not in TIMING]
    assert_equal_to_csv(tensorboard_values(run_dir), csv, "tensorboard", steady, float32=True)
    values, ml_run = mlflow_values(run_dir, "runs")
    assert_equal_to_csv(values, csv, "mlflow", steady)
    assert ml_run.info.status == "FINISHED"
    values, run_id = wandb_values(run_dir)
    assert_equal_to_csv(values, csv, "wandb", steady)
    if same_second:  # the case this parametrization is for did happen
        assert any(p.name.endswith(f"-{run_id}-1") for p in (run_dir / "wandb").iterdir())
    from nsbench.run.trackers import wandb_files

    assert wandb_files.exit_codes(run_dir / "wandb", run_id) == [1, 0]  # one W&B run, interrupted then complete


def test_a_fleet_sweep_is_one_experiment_and_one_group_and_each_run_its_own(tmp_path):
    """launcher=fleet steps every run in one process: each still gets its own tracker runs."""
    from mlflow.tracking import MlflowClient

    from nsbench.run.trackers import wandb_files
    from nsbench.run.trackers.mlflow_sink import default_uri

    sweep = tmp_path / "results" / "sweeps" / "mini" / "smoke"
    run_cli("-m", "launcher=fleet", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true", "seed=0,1",
            "generations=4", ALL, f"hydra.sweep.dir={sweep}")
    points = sorted(p for p in sweep.iterdir() if (p / "run.json").exists())
    assert len(points) == 2
    client = MlflowClient(tracking_uri=default_uri(points[0]))
    runs = client.search_runs([client.get_experiment_by_name("mini_smoke").experiment_id])
    assert sorted(r.info.run_name for r in runs) == [p.name for p in points]
    assert sorted(r.data.tags["seed"] for r in runs) == ["0", "1"] and {r.info.status for r in runs} == {"FINISHED"}
    groups = set()
    for p in points:
        csv = pd.read_csv(p / "metrics.csv")
        assert_equal_to_csv(tensorboard_values(p), csv, "tensorboard", float32=True)
        assert_equal_to_csv(mlflow_values(p, "mini_smoke")[0], csv, "mlflow")
        values, run_id = wandb_values(p)
        assert_equal_to_csv(values, csv, "wandb")
        for path in wandb_files.run_files(p / "wandb", run_id):
            groups |= {r.run.run_group for r in wandb_files.records(path) if r.WhichOneof("record_type") == "run"}
    assert groups == {"mini_smoke"}


def test_a_run_killed_and_resumed_has_every_generation_once_in_each_sink(tmp_path):
    """SIGKILL: nothing finishes the sinks; the resumed run catches each up on what its checkpoint
    holds and the sink lacks, and skips what the sink has."""
    run_dir = tmp_path / "results" / "runs" / "killed"
    args = ["env=inverted_pendulum", "budget=smoke", "rerun=off", "generations=40", "checkpoint_every=5", ALL]
    assert kill_after_checkpoint(args, run_dir, rows=7) < 40, "the run finished before it could be killed"
    run_cli(*args, f"hydra.run.dir={run_dir}")
    csv = pd.read_csv(run_dir / "metrics.csv")
    assert list(csv["generation"]) == list(range(40))
    steady = [c for c in COLUMNS if c not in TIMING]
    assert_equal_to_csv(tensorboard_values(run_dir), csv, "tensorboard", steady, float32=True)
    assert_equal_to_csv(mlflow_values(run_dir, "runs")[0], csv, "mlflow", steady)
    assert_equal_to_csv(wandb_values(run_dir)[0], csv, "wandb", steady)


def test_a_tracker_added_at_resume_gets_the_generations_before_it(tmp_path):
    cfg = smoke_config(env="inverted_pendulum", generations=7, checkpoint_every=2)
    run_dir = tmp_path / "results" / "runs" / "added"
    with pytest.raises(Interrupted):
        run(cfg, run_dir, extra_callbacks=[StopAfter(4)])
    run({**cfg, "tracker": smoke_config(tracker="[tensorboard,mlflow,wandb]")["tracker"]}, run_dir)
    csv = pd.read_csv(run_dir / "metrics.csv")
    steady = [c for c in COLUMNS if c not in TIMING]
    assert_equal_to_csv(tensorboard_values(run_dir), csv, "tensorboard", steady, float32=True)
    assert_equal_to_csv(mlflow_values(run_dir, "runs")[0], csv, "mlflow", steady)
    assert_equal_to_csv(wandb_values(run_dir)[0], csv, "wandb", steady)


def test_another_config_in_the_same_folder_starts_new_tracker_runs_and_keeps_the_old(tmp_path):
    """A run stopped before its first checkpoint keeps nothing to resume, so another config may
    start in its folder (one that kept a checkpoint or a result is refused: tests/integration/
    test_resume.py): the old tracker runs are set aside, not appended to."""
    run_dir = tmp_path / "results" / "runs" / "reused"
    with pytest.raises(Interrupted):
        run(smoke_config(env="inverted_pendulum", checkpoint_every=100, tracker="[tensorboard,wandb]"), run_dir,
            extra_callbacks=[StopAfter(1)])
    first = wandb_values(run_dir)[1]
    run(smoke_config(env="inverted_pendulum", seed=3, tracker="[tensorboard,wandb]"), run_dir)
    assert wandb_values(run_dir)[1] != first
    assert (run_dir / "tb.superseded-1").is_dir() and (run_dir / "wandb.superseded-1").is_dir()
    csv = pd.read_csv(run_dir / "metrics.csv")
    assert_equal_to_csv(tensorboard_values(run_dir), csv, "tensorboard", float32=True)
    assert_equal_to_csv(wandb_values(run_dir)[0], csv, "wandb")


def test_a_missing_tracker_library_is_one_line_before_training(tmp_path):
    run_dir = tmp_path / "r"
    code = ("import sys; sys.modules['mlflow'] = None; sys.argv = ['nsbench', *sys.argv[1:]]; "
            "from nsbench.__main__ import _entry; _entry()")
    proc = subprocess.run([sys.executable, "-c", code, "budget=smoke", "rerun=off", "tracker=[mlflow]",
                           f"hydra.run.dir={run_dir}"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert lines == ['nsbench: error: tracker=mlflow needs the mlflow package: pip install -e ".[tracking]"']
    assert not (run_dir / "metrics.csv").exists()


def test_an_unreachable_mlflow_store_is_one_line_before_training(tmp_path):
    run_dir = tmp_path / "r"
    proc = run_cli("budget=smoke", "rerun=off", "tracker=[mlflow]", "tracker.mlflow.tracking_uri=http://127.0.0.1:9",
                   f"hydra.run.dir={run_dir}", check=False)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("nsbench: error: tracker.mlflow.tracking_uri='http://127.0.0.1:9': "
                                                   "not reachable")
    assert not (run_dir / "metrics.csv").exists()


def test_a_store_that_cannot_be_opened_is_one_line_before_training(tmp_path):
    run_dir = tmp_path / "r"
    proc = run_cli("budget=smoke", "rerun=off", "tracker=[mlflow]", f"tracker.mlflow.tracking_uri={tmp_path / 'mlruns'}",
                   f"hydra.run.dir={run_dir}", check=False)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "cannot be opened (MLflow 3 refuses a file store: give a database, e.g. sqlite:///" in lines[0]
    assert not (run_dir / "metrics.csv").exists()


def test_the_trainer_imports_no_tracker():
    code = ("import sys, nsbench.method.trainer, nsbench.run.runner, nsbench.run.build; "
            "print(sorted(m for m in ('mlflow', 'wandb', 'tensorboard', 'nsbench.run.trackers') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_a_bad_tracker_value_or_key_is_named():
    from nsbench.config import ConfigError, validate

    cfg = smoke_config(tracker="[wandb]")
    with pytest.raises(ConfigError, match=r"^tracker\.wandb\.mode='cloud': allowed are offline, online, disabled$"):
        validate({**cfg, "tracker": {"wandb": {**cfg["tracker"]["wandb"], "mode": "cloud"}}})
    with pytest.raises(ConfigError, match=r"^tracker\.wandb\.projetc='x': not a key of the wandb tracker; "
                                              r"did you mean tracker\.wandb\.project\?$"):
        validate({**cfg, "tracker": {"wandb": {**cfg["tracker"]["wandb"], "projetc": "x"}}})
    with pytest.raises(ConfigError, match=r"^tracker='aim': allowed are tensorboard, mlflow, wandb$"):
        validate({**cfg, "tracker": {"aim": {}}})
