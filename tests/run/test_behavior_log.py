"""behaviors.npz: every member's final BC point per generation, kept across a resume."""

import numpy as np

from nsbench.core.records import GenerationRecord, Rollouts
from nsbench.results.run_folder import read_behavior_arrays as read
from nsbench.run.behavior_log import BehaviorLog


def record(g, m=4, length=3, dim=2):
    rng = np.random.default_rng(g)
    pop = Rollouts(rng.normal(size=m), rng.normal(size=(m, length * dim)), np.zeros((m, length, 2)),
                   np.full(m, 5), np.zeros((m, 1)), np.zeros((m, 1)), np.ones(m))
    centre = Rollouts(*(np.asarray(v)[:1] for v in (pop.returns, pop.behaviors, pop.traces, pop.steps,
                                                    pop.obs_sum, pop.obs_sumsq, pop.obs_count)))
    return GenerationRecord(g, {}, pop, centre, np.zeros(m), None)


def test_last_bc_point_of_every_member_and_the_centre_per_generation(tmp_path):
    log = BehaviorLog(tmp_path, bc_dim=2, every=0)
    recs = [record(g) for g in range(3)]
    for r in recs:
        log.on_generation(r)
    log.save()
    saved = read(tmp_path)
    assert list(saved["generation"]) == [0, 1, 2] and saved["final"].shape == (3, 5, 2)
    np.testing.assert_allclose(saved["final"][1, :4], recs[1].population.behaviors.reshape(4, 3, 2)[:, -1], rtol=1e-6)
    np.testing.assert_allclose(saved["final"][1, 4], recs[1].centre.behaviors.reshape(3, 2)[-1], rtol=1e-6)
    np.testing.assert_allclose(saved["returns"][2, :4], recs[2].population.returns, rtol=1e-6)


def test_a_resumed_run_keeps_the_generations_before_its_checkpoint(tmp_path):
    log = BehaviorLog(tmp_path, bc_dim=2, every=2)
    for g in range(5):  # saved after generations 1 and 3; generation 4 is lost with the process
        log.on_generation(record(g))
    assert list(read(tmp_path)["generation"]) == [0, 1, 2, 3]
    resumed = BehaviorLog(tmp_path, bc_dim=2, every=2, start=2)  # the checkpoint was at generation 2
    for g in range(2, 5):
        resumed.on_generation(record(g))
    resumed.save()
    saved = read(tmp_path)
    assert list(saved["generation"]) == [0, 1, 2, 3, 4]
    np.testing.assert_allclose(saved["final"][3, :4], record(3).population.behaviors.reshape(4, 3, 2)[:, -1], rtol=1e-6)
