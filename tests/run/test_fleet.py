"""A run stepped in a fleet (nsbench/run/fleet.py) ends bit for bit where the same run alone ends."""

import json

import pandas as pd
import pytest

from nsbench.config.store import compose_config
from nsbench.core.metrics import TIMING
from nsbench.run import runner
from nsbench.run.fleet import FleetJob, evaluator_key, run_fleet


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

    monkeypatch.setattr("nsbench.run.fleet.RunSession", Breaks)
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


# A fleet against the same runs alone, by JAX backend. On JAX's CPU backend: bit for bit (measured;
# the runs here have no AE, whose stacked step a backend=mjx fleet takes on every core: 1e-9 of
# one thread, tests/novelty/test_together.py). On a GPU, XLA promises no equality across batch
# shapes (a fleet's batch of worlds is not a lone run's), so float32 sums may round differently:
# float columns within 1e-4 relative (derived, not measured: float32's 1.2e-7 per step, amplified
# as in the parity tests, which allow up to 4e-4 on InvertedPendulum's observations), every other
# column exact. A rank flip from such a difference changes the ES update and then the whole run:
# on a GPU this test would then fail, and say that the tolerance cannot hold over many generations.
FLEET_TOLERANCE = {"cpu": None, "gpu": dict(rtol=1e-4, atol=0.0)}


def fleet_tolerance(backend: str):
    """None: bit for bit; else the float columns' rtol and atol."""
    return FLEET_TOLERANCE["cpu" if backend == "cpu" else "gpu"]


def assert_fleet_equals_alone(fleet: pd.DataFrame, alone: pd.DataFrame, tolerance) -> None:
    if tolerance is None:
        pd.testing.assert_frame_equal(fleet, alone, check_exact=True)
        return
    floats = [c for c in alone.columns if pd.api.types.is_float_dtype(alone[c])]
    pd.testing.assert_frame_equal(fleet.drop(columns=floats), alone.drop(columns=floats), check_exact=True)
    pd.testing.assert_frame_equal(fleet[floats], alone[floats], check_exact=False, **tolerance)


def test_on_mjx_a_run_in_a_fleet_matches_the_same_run_alone_on_mjx(tmp_path):
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")
    import jax

    cfgs = [_config("env=inverted_pendulum", "backend=mjx", f"method={m}", f"seed={s}")
            for s, m in enumerate(["es", "nsr_knn"])]
    for i, cfg in enumerate(cfgs):
        runner.run(cfg, tmp_path / f"alone{i}")
    run_fleet([FleetJob(cfg, tmp_path / f"fleet{i}") for i, cfg in enumerate(cfgs)])
    tolerance = fleet_tolerance(jax.default_backend())  # which of the two applies: JAX's backend here
    for i in range(len(cfgs)):
        a, b = _metrics(tmp_path / f"alone{i}"), _metrics(tmp_path / f"fleet{i}")
        assert_fleet_equals_alone(b, a, tolerance)


def test_the_tolerance_is_exact_on_the_cpu_and_on_a_gpu_relative_for_floats_only():
    assert fleet_tolerance("cpu") is None
    assert all(fleet_tolerance(b) == {"rtol": 1e-4, "atol": 0.0} for b in ("gpu", "cuda", "rocm"))
    alone = pd.DataFrame({"generation": [0, 1], "centre_return": [100.0, 200.0]})
    assert_fleet_equals_alone(alone.assign(centre_return=[100.005, 200.0]), alone, fleet_tolerance("gpu"))
    for off in (alone.assign(centre_return=[100.02, 200.0]), alone.assign(generation=[0, 2])):
        with pytest.raises(AssertionError):  # a float beyond 1e-4, or any integer column off by one
            assert_fleet_equals_alone(off, alone, fleet_tolerance("gpu"))
    with pytest.raises(AssertionError):
        assert_fleet_equals_alone(alone.assign(centre_return=[100.005, 200.0]), alone, fleet_tolerance("cpu"))


def test_the_fleets_novelty_threads_one_on_the_cpu_backends_the_cores_on_mjx_or_as_set(monkeypatch):
    from nsbench.config import ConfigError
    from nsbench.run.fleet import fleet_threads

    monkeypatch.setattr("os.sched_getaffinity", lambda pid: {0, 1, 2, 3, 4, 5}, raising=False)
    cpu = [FleetJob(_config("env=inverted_pendulum"), None), FleetJob(_config("env=hopper"), None)]
    mjx = [FleetJob(dict(_config("env=hopper"), backend="mjx"), None) for _ in range(2)]
    assert fleet_threads(cpu) == 1
    assert fleet_threads(mjx) == 6
    assert fleet_threads(mjx[:1] + cpu[:1]) == 1  # a CPU physics run in the fleet: its workers hold the cores
    assert fleet_threads(cpu, 3) == 3 and fleet_threads(mjx, 1) == 1
    for bad in (0, -2, 2.5, "4", True):
        with pytest.raises(ConfigError, match=rf"hydra.launcher.threads={bad!r}: allowed: a whole number >= 1"):
            fleet_threads(cpu, bad)


def test_the_fleet_steps_with_its_threads_and_gives_the_process_its_own_back(tmp_path, monkeypatch):
    import torch

    import nsbench.run.fleet as fleet

    seen, before = [], torch.get_num_threads()
    monkeypatch.setattr(fleet, "_run_group", lambda group, on_done, timings: seen.append(torch.get_num_threads()))
    run_fleet([FleetJob(_config("env=inverted_pendulum"), tmp_path / "a")], threads=before + 1)
    assert seen == [before + 1] and torch.get_num_threads() == before
    run_fleet([FleetJob(_config("env=inverted_pendulum"), tmp_path / "b")])
    assert seen[-1] == 1 and torch.get_num_threads() == before
