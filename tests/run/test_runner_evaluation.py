"""The final centre's evaluation episodes (evaluation.episodes): K fixed starting states, the same
for every run of a study, recorded in run.json and carried to the tidy frames."""

import math

import numpy as np
import yaml

from nsbench.config import config_hash
from nsbench.core import seeding
from nsbench.method.trainer import Trainer
from nsbench.results import tables
from nsbench.run import runner
from tests.helpers import smoke_config


def _run(cfg, run_dir):
    """runner.run, with the config file the CLI writes beside it (tables.load reads it)."""
    info = runner.run(cfg, run_dir)
    (run_dir / ".hydra").mkdir(exist_ok=True)
    (run_dir / ".hydra" / "config.yaml").write_text(yaml.safe_dump(cfg))
    return info


def test_a_run_records_its_final_centres_k_evaluation_episodes_and_repeats_them(tmp_path):
    cfg = smoke_config(**{"env": "inverted_pendulum", "method": "nsr_knn", "evaluation.episodes": 3})
    a, b = _run(cfg, tmp_path / "a"), _run(cfg, tmp_path / "b")
    ev = a["evaluation"]
    assert ev["episodes"] == 3 and len(ev["returns"]) == 3 and ev["seed"] == cfg["evaluation"]["seed"]
    assert ev["mean"] == float(np.mean(ev["returns"])) and all(r > 0 for r in ev["returns"])
    assert b["evaluation"] == ev  # the same config and seed: the same episodes, bit for bit
    runs = tables.load(tmp_path, per="run")
    assert runs["evaluation_return"].tolist() == [ev["mean"], ev["mean"]]


def test_every_run_is_evaluated_on_the_same_starting_states_whatever_its_seed_or_method(tmp_path, monkeypatch):
    seen = []
    original = Trainer.evaluate_centre

    def recording(self, reset_seeds):
        seen.append(np.asarray(reset_seeds).tolist())
        return original(self, reset_seeds)

    monkeypatch.setattr(Trainer, "evaluate_centre", recording)
    for seed, method in [(0, "es"), (1, "es"), (2, "ns_knn")]:
        runner.run(smoke_config(**{"env": "inverted_pendulum", "method": method, "seed": seed,
                                   "evaluation.episodes": 4}), tmp_path / f"{method}{seed}")
    assert len(seen) == 3 and seen[0] == seen[1] == seen[2] and len(set(seen[0])) == 4
    assert seen[0] != seeding.evaluation_seeds(7, 4).tolist()  # evaluation.seed chooses them


def test_no_episodes_asked_records_none_and_keeps_the_configs_identity(tmp_path):
    cfg = smoke_config(env="inverted_pendulum", method="es")
    info = _run(cfg, tmp_path)
    assert "evaluation" not in info
    assert math.isnan(tables.load(tmp_path, per="run")["evaluation_return"].iloc[0])
    older = {k: v for k, v in cfg.items() if k != "evaluation"}  # a run made before the key existed
    assert config_hash(cfg) == config_hash(older)
    assert config_hash(smoke_config(**{"env": "inverted_pendulum", "method": "es", "evaluation.episodes": 2})) \
        != config_hash(cfg)
