"""A run stepped in a fleet (nsbench/fleet.py) ends bit for bit where the same run alone ends."""

import json

import pandas as pd
import pytest

from nsbench import runner
from nsbench.config.store import compose_config
from nsbench.fleet import FleetJob, evaluator_key, run_fleet
from nsbench.metrics import TIMING


def _config(*overrides):
    return compose_config(["budget=smoke", "rerun=off", "quiet=true", "plot=false", *overrides])


# Two groups (InvertedPendulum, Hopper) and the authors' variant (stochastic policy, observation
# normalisation per run, their BC sampling) with two evaluation workers; ES, kNN, AE and sequence-AE novelty.
CONFIGS = {
    "ip_es": ("env=inverted_pendulum", "method=es", "seed=0"),
    "ip_ns_ae": ("env=inverted_pendulum", "method=ns_ae", "seed=1"),
    "ip_nsr_ae": ("env=inverted_pendulum", "method=nsr_ae", "seed=5"),  # trains together with ip_ns_ae
    "ip_nsr_knn": ("env=inverted_pendulum", "method=nsr_knn", "seed=2", "es.population=10"),
    "hopper_ns_knn": ("env=hopper", "method=ns_knn", "seed=0"),
    "hopper_ns_seq_ae": ("env=hopper", "method=ns_seq_ae", "seed=6"),  # alone in the fleet; masks by episode length
    "ip_authors_a": ("env=inverted_pendulum", "method=ns_knn", "variant=authors", "seed=3", "workers=2",
                     "es.obs_norm=true"),
    "ip_authors_b": ("env=inverted_pendulum", "method=nsr_ae", "variant=authors", "seed=4", "workers=2",
                     "es.obs_norm=true", "generations=5"),
}


def _metrics(run_dir):
    return pd.read_csv(run_dir / "metrics.csv").drop(columns=list(TIMING))


def _batch_sizes(monkeypatch, cls, method) -> list:
    """Record how many scorers each call of cls.method (score_many, update_many) stacked."""
    sizes, original = [], getattr(cls, method)

    def spy(scorers, *args):
        sizes.append(len(scorers))
        return original(scorers, *args)
    monkeypatch.setattr(cls, method, staticmethod(spy))
    return sizes


def test_every_run_of_a_fleet_matches_the_same_run_alone(tmp_path, monkeypatch):
    from nsbench.novelty import AENovelty

    cfgs = {name: _config(*o) for name, o in CONFIGS.items()}
    for name, cfg in cfgs.items():
        runner.run(cfg, tmp_path / "alone" / name)
    done = []
    jobs = [FleetJob(cfg, tmp_path / "fleet" / name, f"[{name}] ") for name, cfg in cfgs.items()]
    scored, trained = _batch_sizes(monkeypatch, AENovelty, "score_many"), _batch_sizes(monkeypatch, AENovelty, "update_many")
    run_fleet(jobs, on_done=done.append)
    assert max(scored) == 2 and max(trained) == 2  # the two AE runs of one group were stacked
    assert len({evaluator_key(j.cfg) for j in jobs}) == 3  # the groups the fleet formed
    assert sorted(j.label for j in done) == sorted(j.label for j in jobs)  # each reported once
    for name in cfgs:
        alone, fleet = tmp_path / "alone" / name, tmp_path / "fleet" / name
        pd.testing.assert_frame_equal(_metrics(fleet), _metrics(alone), check_exact=True)
        a, b = (json.loads((d / "run.json").read_text()) for d in (alone, fleet))
        assert (b["status"], b["config_hash"], b["final_performance"]) == ("complete", a["config_hash"],
                                                                           a["final_performance"])
        assert not (fleet / "checkpoint.pt").exists()


def test_a_failing_run_is_marked_failed_and_the_others_finish(tmp_path, monkeypatch):
    class Breaks(runner.RunSession):
        def __init__(self, cfg, run_dir, *args, **kwargs):
            super().__init__(cfg, run_dir, *args, **kwargs)
            if run_dir.name == "bad":
                tell = self.trainer.tell

                def broken(pending, out, t_eval, **kw):
                    if pending.generation == 1:
                        raise FloatingPointError("a NaN in generation 1")
                    return tell(pending, out, t_eval, **kw)
                self.trainer.tell = broken

    monkeypatch.setattr("nsbench.fleet.RunSession", Breaks)
    jobs = [FleetJob(_config("env=inverted_pendulum", f"seed={s}"), tmp_path / name) for s, name in
            enumerate(["good", "bad", "also_good"])]
    run_fleet(jobs)
    status = {j.run_dir.name: json.loads((j.run_dir / "run.json").read_text())["status"] for j in jobs}
    assert status == {"good": "complete", "bad": "failed", "also_good": "complete"}
    assert "a NaN in generation 1" in json.loads((tmp_path / "bad" / "run.json").read_text())["error"]


def test_a_bad_grid_point_stops_the_fleet_before_anything_runs(tmp_path):
    from nsbench.config import ConfigError

    good = _config("env=inverted_pendulum")
    bad = dict(_config("env=inverted_pendulum"), generations=-3)
    with pytest.raises(ConfigError, match="generations"):
        run_fleet([FleetJob(good, tmp_path / "good"), FleetJob(bad, tmp_path / "bad")])
    assert not (tmp_path / "good").exists()


def test_on_mjx_a_run_in_a_fleet_matches_the_same_run_alone_on_mjx(tmp_path):
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    cfgs = [_config("env=inverted_pendulum", "backend=mjx", f"method={m}", f"seed={s}")
            for s, m in enumerate(["es", "nsr_knn"])]
    for i, cfg in enumerate(cfgs):
        runner.run(cfg, tmp_path / f"alone{i}")
    run_fleet([FleetJob(cfg, tmp_path / f"fleet{i}") for i, cfg in enumerate(cfgs)])
    for i in range(len(cfgs)):
        a, b = _metrics(tmp_path / f"alone{i}"), _metrics(tmp_path / f"fleet{i}")
        pd.testing.assert_frame_equal(b, a, check_exact=True)
