"""A run's identity (config_hash): stable across releases, blind to presentation keys and to an
option set to its default."""

import pytest

from nsbench.config import config_hash, schema, validate
from tests.helpers import smoke_config


# Config hashes of runs made before the schema existed: a run's identity must never move, or
# finished sweeps would be recomputed (and resumed runs would not find their checkpoints).
GOLDEN_HASHES = {
    "env=inverted_pendulum method=nsr_ae budget=quick": "cbe8d5bf4f4c811b",
    "env=hopper method=es budget=paper": "05a9a58409379102",
    "env=half_cheetah method=ns_knn budget=smoke": "079f10e63a68025b",
    "env=inverted_double_pendulum method=ns_ae budget=quick": "763fc0f4654dd43f",
    "env=hopper method=nsr_knn budget=quick": "db01bf7da91acb28",
}


@pytest.mark.parametrize("overrides", sorted(GOLDEN_HASHES))
def test_run_identities_are_unchanged(overrides):
    from nsbench.config.store import compose_config

    for rerun in ("off", "save"):  # presentation: never part of the identity
        assert config_hash(compose_config(overrides.split() + [f"rerun={rerun}"])) == GOLDEN_HASHES[overrides]


def test_presentation_keys_are_left_out_of_identity_and_folder_names():
    from nsbench.config.store import OVERRIDE_DIRNAME_EXCLUDES

    cfg = smoke_config()
    changed = {**cfg, "quiet": not cfg["quiet"], "workers": 7, "progress_every": 3, "checkpoint_every": 0,
               "plot": False, "rerun": {**cfg["rerun"], "mode": "save", "bodies": 0}, "save_behaviors": True,
               "kernels": "native",
               "tracker": smoke_config(tracker="[tensorboard,mlflow]")["tracker"]}
    assert config_hash(changed) == config_hash(cfg)
    assert config_hash({**cfg, "seed": 1}) != config_hash(cfg)
    assert set(schema.PRESENTATION_KEYS) == {"quiet", "plot", "progress_every", "workers", "checkpoint_every", "rerun",
                                             "save_behaviors", "tracker", "kernels"}
    assert set(schema.PRESENTATION_KEYS) <= set(OVERRIDE_DIRNAME_EXCLUDES)


def test_an_option_set_to_its_default_or_absent_leaves_the_identity_alone():
    cfg = smoke_config(method="ns_knn")
    older = {**cfg, "es": {k: v for k, v in cfg["es"].items() if k not in ("update", "ranks", "layerwise")},
             "novelty": {k: v for k, v in cfg["novelty"].items() if k not in ("sequential", "zero_until_k")}}
    older.pop("variant")
    assert config_hash(older) == config_hash(cfg)  # a run folder written before the options existed
    validate(older)
    renamed = {**cfg, "es": {**cfg["es"], "layerwise": True}}
    one_layer = {**cfg, "es": {**cfg["es"], "update": "one_layer"}}
    assert config_hash(renamed) == config_hash(one_layer) != config_hash(cfg)
