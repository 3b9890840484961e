"""The trainer as Algorithm 2: what it hands the ES, the scorer and its callbacks; numerical faults."""

import sys

import numpy as np
import pandas as pd
import pytest

from nsbench.core.records import Rollouts
from nsbench.method.es import ES
from nsbench.method.pressure import RewardPressure
from nsbench.method.trainer import NumericalError, Trainer
from nsbench.novelty import KNNNovelty


def _fake_eval(returns):
    def run(params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False, generation=None):
        m = len(params)
        r = np.asarray(returns(m), dtype=np.float64)
        return Rollouts(r, np.zeros((m, 4)), np.zeros((m, 2, 2)), np.ones(m, dtype=np.int64), np.zeros((m, 1)),
                        np.zeros((m, 1)), np.ones(m, dtype=np.int64))
    return run


def test_nan_member_return_gets_worst_rank_and_is_counted():
    es = ES(np.zeros(3), seed=0, population=4)

    def returns(m):
        r = np.arange(m, dtype=float)
        r[1] = np.nan
        return r

    t = Trainer(es=es, evaluate=_fake_eval(returns), pressure=RewardPressure(), generations=2, seed=0)
    hist = t.run()
    assert hist[0]["nonfinite_members"] == 1 and np.isfinite(es.theta).all()


def test_nan_centre_return_stops_the_run_naming_generation_and_quantity():
    es = ES(np.zeros(3), seed=0, population=4)
    t = Trainer(es=es, evaluate=_fake_eval(lambda m: np.r_[np.zeros(m - 1), np.nan]), pressure=RewardPressure(),
                generations=3, seed=0)
    with pytest.raises(NumericalError, match="generation 0: centre return is nan"):
        t.run()


def test_a_generation_whose_every_member_is_nonfinite_stops_the_run_before_its_update():
    es = ES(np.zeros(3), seed=0, population=4)
    before = es.theta.copy()
    t = Trainer(es=es, evaluate=_fake_eval(lambda m: np.r_[np.full(m - 1, np.inf), 0.0]), pressure=RewardPressure(),
                generations=3, seed=0)
    with pytest.raises(NumericalError, match="generation 0: every one of the 4 members' returns or novelty is NaN/Inf"):
        t.run()
    assert np.array_equal(es.theta, before)


def _behaviour_eval(params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False, generation=None):
    """Return = -|theta|^2; behaviour = theta's first two coordinates (a known, smooth task)."""
    m = len(params)
    r = -np.sum(params**2, axis=1)
    return Rollouts(r, params[:, :2].copy(), np.zeros((m, 2, 2)), np.full(m, 3, dtype=np.int64), np.zeros((m, 1)),
                    np.zeros((m, 1)), np.ones(m, dtype=np.int64))


def test_es_without_novelty_logs_no_novelty_and_climbs_the_reward():
    t = Trainer(es=ES(np.ones(4), seed=0, population=8), evaluate=_behaviour_eval, pressure=RewardPressure(),
                generations=30, seed=0)
    hist = t.run()
    assert all(np.isnan(h["novelty_mean"]) and np.isnan(h["model_loss"]) for h in hist)
    assert hist[-1]["centre_return"] > hist[0]["centre_return"]
    assert [h["env_steps"] for h in hist[:2]] == [27, 54]  # 8 members + the centre, 3 steps each


def test_pure_novelty_archives_population_and_centre_and_tells_the_callbacks():
    records = []

    class Keep:
        def on_generation(self, record):
            records.append(record)

    scorer = KNNNovelty(2, k=3, archive_size=100)
    t = Trainer(es=ES(np.zeros(4), seed=0, population=6), evaluate=_behaviour_eval,
                pressure=RewardPressure(initial=0.0), generations=3, seed=0, scorer=scorer, callbacks=[Keep()])
    t.run()
    assert len(scorer.archive) == 3 * 7  # every member and the centre, each generation
    assert [r.generation for r in records] == [0, 1, 2] and records[-1].archive.shape == (21, 2)
    assert records[0].metrics["novelty_mean"] == 0.0  # nothing archived yet: every member ties at 0
    assert records[1].metrics["novelty_mean"] > 0 and records[1].novelty.shape == (6,)


@pytest.mark.parametrize("centre_eval", ["with_population", "after_update"])
def test_an_online_ae_trains_on_this_generations_behaviours_alone(centre_eval):
    """novelty.buffer=online (the paper's Sec. V-B conjecture: no behaviour buffer): when the AE
    trains, its training set is that generation's members and centre (with after_update, the
    updated centre, as the authors' order has it), nothing older."""
    from nsbench.run.build import make_scorer
    from tests.helpers import smoke_config

    cfg = smoke_config(method="ns_ae", **{"novelty.buffer": "online", "es.population": 6,
                                          "es.centre_eval": centre_eval})
    scorer = make_scorer(cfg, 2)
    records = []

    class Keep:
        def on_generation(self, record):  # the archive is a view of the ring buffer: copied as it is now
            records.append((record, record.archive.copy()))

    t = Trainer(es=ES(np.ones(4), seed=0, population=6), evaluate=_behaviour_eval, pressure=RewardPressure(initial=0.0),
                generations=4, seed=0, scorer=scorer, callbacks=[Keep()], centre_eval=centre_eval)
    t.run()
    assert len({r.centre.behaviors.tobytes() for r, _ in records}) == 4  # the generations differ
    for record, trained_on in records:
        generation = np.r_[record.population.behaviors, record.centre.behaviors]  # 6 members, 1 centre
        assert trained_on.shape == (7, 2)
        np.testing.assert_array_equal(np.sort(trained_on, axis=0), np.sort(generation, axis=0))


def test_state_dict_resumes_bit_for_bit():
    def make():
        return Trainer(es=ES(np.ones(4), seed=3, population=6), evaluate=_behaviour_eval,
                       pressure=RewardPressure(initial=1.0, adapt=True, patience=1), generations=6, seed=3,
                       scorer=KNNNovelty(2, k=2, archive_size=10))
    whole = make().run()
    first = make()
    first.generations = 3
    first.run()
    resumed = make()
    resumed.load_state_dict(first.state_dict())
    rest = resumed.run()
    drop = ["eval_seconds", "generation_seconds"]
    pd.testing.assert_frame_equal(pd.DataFrame(rest).drop(columns=drop), pd.DataFrame(whole).drop(columns=drop))


def test_the_trainer_imports_no_simulator():
    import subprocess

    code = ("import sys, nsbench.method.trainer; bad = [m for m in ('mujoco', 'gymnasium') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_centre_samples_its_actions_only_when_asked():
    seen = []

    def spy(params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False, generation=None):
        seen.append(noise_seeds)
        return _behaviour_eval(params, reset_seeds)

    for action in ("mean", "sample"):
        Trainer(es=ES(np.ones(4), seed=0, population=4), evaluate=spy, pressure=RewardPressure(), generations=1,
                seed=0, stochastic=True, centre_action=action).run()
    assert seen[0][-1] == -1 and seen[1][-1] >= 0 and seen[0][:-1].tolist() == seen[1][:-1].tolist()


def test_after_update_replays_the_authors_order_of_a_generation():
    """es.centre_eval=after_update, as es_trainer.py run_epoch orders an iteration (rajcscw/novelty-
    guided-rl at 612a1c7): the members around theta_g are scored and archived; theta is updated; the
    updated theta_{g+1} runs its own episode, whose return is generation g's logged score and sets w,
    and whose behaviour enters the archive (then the model trains) before generation g+1 is scored,
    so each member is scored against an archive holding its own parent."""
    calls, events = [], []

    def evaluate(params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False, generation=None, **kw):
        m = len(params)
        calls.append(params.copy())
        beh = params[:, :2].reshape(m, 1, 2)
        return Rollouts(params.sum(axis=1), beh.reshape(m, -1), beh, np.ones(m, dtype=np.int64), np.zeros((m, 1)),
                        np.zeros((m, 1)), np.ones(m, dtype=np.int64))

    class Spy:
        enabled = True

        def __init__(self):
            self.archive = []

        def score(self, b, steps=None):
            events.append(("score", [tuple(r) for r in self.archive]))
            return np.zeros(len(b))

        def add(self, b, centre=True, steps=None):
            events.append(("add", len(b), centre))
            self.archive += [tuple(r) for r in np.asarray(b)]

        def update(self):
            events.append(("update",))
            return 0.5

        def archive_data(self):
            return np.asarray(self.archive)

    class Pressure(RewardPressure):
        seen = []

        def update(self, r):
            Pressure.seen.append(r)
            super().update(r)

    es = ES(np.full(3, 0.5), seed=0, population=4)
    t = Trainer(es=es, evaluate=evaluate, pressure=Pressure(), generations=2, seed=0, scorer=Spy(),
                centre_eval="after_update")
    thetas = []
    t.callbacks.append(type("C", (), {"on_generation": lambda self, r: thetas.append(es.theta.copy())})())
    hist = t.run()
    assert [len(c) for c in calls] == [4, 1, 4, 1]  # members, then the updated centre alone
    for g in range(2):
        np.testing.assert_array_equal(calls[2 * g + 1][0], thetas[g])  # the centre run is theta after update g
        assert hist[g]["centre_return"] == thetas[g].sum() == Pressure.seen[g]
    assert events[:4] == [("score", []), ("add", 4, False), ("add", 1, True), ("update",)]
    parent = tuple(thetas[0][:2])
    assert events[4][0] == "score" and events[4][1][-1] == parent  # generation 1 scored against its parent
    assert hist[0]["model_loss"] == 0.5
