"""MLflow: one experiment per sweep, one MLflow run per nsbench run, in a local SQLite store by
default (<results>/mlflow.db; `mlflow ui --backend-store-uri sqlite:///results/mlflow.db`) or any
tracking URI. Params: the resolved config, flattened; tags: config hash, seed, variant, git commit;
at the end the learning curve, metrics.csv and the recording as artifacts."""

from __future__ import annotations

import fcntl
import time
import urllib.request
from pathlib import Path

from nsbench.config.checks import ConfigError
from nsbench.results.run_folder import flatten, results_root, sweep_group

STATUS = {"complete": "FINISHED", "interrupted": "KILLED", "failed": "FAILED"}
PARAMS_PER_BATCH = 100  # MLflow's limit per log_batch


def default_uri(run_dir: Path) -> str:
    return f"sqlite:///{results_root(run_dir) / 'mlflow.db'}"


def check(opts: dict) -> None:
    """The store a user names must answer before training: an http(s) server its /health within 5 s
    (MLflow's own client retries for minutes), any other URI a query. The default (SQLite beside
    the sweeps) is made on first use."""
    uri = opts.get("tracking_uri")
    if not uri:
        return
    if uri.startswith(("http://", "https://")):
        try:
            urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=5).close()
        except OSError as exc:
            raise ConfigError(f"tracker.mlflow.tracking_uri={uri!r}: not reachable "
                              f"({getattr(exc, 'reason', exc)}); start the server or give another URI") from None
        return
    try:
        _client(uri)
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if "filesystem tracking backend" in str(exc):
            first = ("MLflow 3 refuses a file store: give a database, e.g. sqlite:///results/mlflow.db (or set "
                     "MLFLOW_ALLOW_FILE_STORE=true)")
        raise ConfigError(f"tracker.mlflow.tracking_uri={uri!r}: cannot be opened ({first})") from None


def _client(uri: str):
    import logging

    from mlflow.tracking import MlflowClient

    for name in ("mlflow", "alembic"):  # "Creating initial MLflow database tables..." on every new store
        logging.getLogger(name).setLevel(logging.WARNING)

    if not uri.startswith("sqlite:///"):
        client = MlflowClient(tracking_uri=uri)
        client.search_experiments(max_results=1)
        return client
    db = Path(uri.removeprefix("sqlite:///"))
    db.parent.mkdir(parents=True, exist_ok=True)
    with open(db.with_name(db.name + ".lock"), "w") as lock:  # the jobs of a sweep: one creates the tables
        fcntl.flock(lock, fcntl.LOCK_EX)
        client = MlflowClient(tracking_uri=uri)
        client.search_experiments(max_results=1)
    return client


def open_sink(opts: dict, info):
    return MLflowSink(opts, info)


class MLflowSink:
    def __init__(self, opts: dict, info):
        saved = info.saved or {}
        self.uri = opts.get("tracking_uri") or default_uri(info.run_dir)
        self.client = client = _client(self.uri)
        self.artifacts = bool(opts.get("artifacts", True))
        run_id = saved.get("run_id") if saved.get("tracking_uri") == self.uri else None  # another store: a new run
        if run_id is not None and not self._exists(run_id):
            run_id = None  # the store lost it (a deleted database): a new run, caught up from the history
        if run_id is not None:  # resumed: the same MLflow run, from the step after its last
            client.update_run(run_id, status="RUNNING")
            history = client.get_metric_history(run_id, "generation")
            self.logged_through = max((m.step for m in history), default=-1)
        else:
            experiment = self._experiment(opts.get("experiment") or sweep_group(info.run_dir), info.run_dir)
            run_id = client.create_run(experiment, tags=info.tags, run_name=info.name).info.run_id
            self._log_params(run_id, info.config)
            self.logged_through = -1
        self.run_id = run_id

    def _exists(self, run_id: str) -> bool:
        try:
            self.client.get_run(run_id)
            return True
        except Exception:
            return False

    def _experiment(self, name: str, run_dir: Path) -> str:
        found = self.client.get_experiment_by_name(name)
        if found is not None:
            return found.experiment_id
        location = None
        if self.uri == default_uri(run_dir):  # artifacts beside the database, not in the working folder
            location = (results_root(run_dir) / "mlartifacts" / name).as_uri()
        try:
            return self.client.create_experiment(name, artifact_location=location)
        except Exception:  # another job of the sweep created it first
            found = self.client.get_experiment_by_name(name)
            if found is None:
                raise
            return found.experiment_id

    def _log_params(self, run_id: str, config: dict) -> None:
        from mlflow.entities import Param

        flat = {k: str(v) for k, v in flatten({k: v for k, v in config.items() if k != "hydra"}).items()}
        items = sorted(flat.items())
        for i in range(0, len(items), PARAMS_PER_BATCH):
            self.client.log_batch(run_id, params=[Param(k, v) for k, v in items[i: i + PARAMS_PER_BATCH]])

    def state(self) -> dict:
        return {"run_id": self.run_id, "tracking_uri": self.uri}

    def log(self, step: int, values: dict) -> None:
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        self.client.log_batch(self.run_id, metrics=[Metric(k, float("nan") if v is None else float(v), now, step)
                                                    for k, v in values.items()])
        self.logged_through = step

    def finish(self, status: str, artifacts) -> None:
        if self.artifacts:
            for path in artifacts:
                self.client.log_artifact(self.run_id, str(path))
        self.client.set_terminated(self.run_id, STATUS[status])
