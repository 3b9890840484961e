"""The schema: every key has a meaning and a check, the methods compose from it, and its defaults
that depend on the machine (workers)."""

import dataclasses

from nsbench.config import schema
from tests.helpers import smoke_config


def test_every_schema_key_has_a_meaning_and_a_check():
    for section in [schema.Run, *schema.SECTIONS.values(), *schema.NOVELTY_KINDS.values(), *schema.TRACKERS.values()]:
        for f in dataclasses.fields(section):
            assert f.metadata["meaning"], (section.__name__, f.name)
            is_section = f.name in schema.SECTIONS or f.name in ("novelty", "tracker")
            assert (f.metadata["check"] is None) == is_section, (section.__name__, f.name)


def test_the_methods_compose_their_novelty_and_pressure_from_the_schema():
    from nsbench.config.store import method_options

    kinds = method_options()
    assert kinds == {"es": None, "ns_knn": "knn", "nsr_knn": "knn", "ns_ae": "ae", "nsr_ae": "ae",
                     "ns_seq_ae": "seq_ae", "nsr_seq_ae": "seq_ae"}
    for method, kind in kinds.items():
        cfg = smoke_config(method=method)
        if kind is None:
            assert cfg["novelty"] is None
        else:
            assert cfg["novelty"] == schema.defaults(schema.NOVELTY_KINDS[kind])
        rule = "reward" if method == "es" else "novelty" if method.startswith("ns_") else "adaptive"
        assert cfg["pressure"] == schema.defaults(schema.PRESSURE_RULES[rule])
    assert smoke_config(rerun="serve")["rerun"] == schema.defaults(schema.Rerun(mode="serve"))


def test_workers_default_to_every_cpu_the_run_may_use():
    import os

    from nsbench.run.build import resolve_workers
    assert smoke_config()["workers"] == "auto"
    assert resolve_workers(smoke_config(budget="quick")) == len(os.sched_getaffinity(0))
    assert resolve_workers(smoke_config()) == 1  # 7 members x 200 steps: workers would not pay for their start-up
    assert resolve_workers(smoke_config(workers=3)) == 3
    assert smoke_config(launcher="local")["workers"] == 1  # one job per core: one worker each
