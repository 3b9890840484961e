"""The bench's floor replays nsbench's very trajectories (its timings are printed by `make bench`,
never asserted here)."""

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from nsbench.bench.evaluation import record_controls
from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec


@pytest.mark.parametrize("gym_id,kwargs", [("HalfCheetah-v5", {}), ("Hopper-v5", {"terminate_when_unhealthy": False})])
def test_floor_replays_the_trajectories_nsbench_ran(gym_id, kwargs):
    task = TaskSpec("t", gym_id, 60, "forward_offset_xz", "root_xz", {}, kwargs)
    ev = PopulationEvaluator(task, behavior_length=10, backend="mujoco")
    params = np.random.default_rng(0).normal(scale=0.3, size=(4, ev.policy.n_params))
    seeds = [5, 6, 7, 8]
    state0, controls = record_controls(ev, params, seeds)
    final_qpos = ev.vec.qpos(np.arange(4)).copy()  # where nsbench's own episodes ended
    assert np.abs(controls).sum(axis=(1, 2)).min() > 0  # every member's actions were captured

    model, fs = ev.vec.model, ev.vec.frame_skip
    with rollout.Rollout(nthread=2) as r:
        state, _ = r.rollout(model, [mujoco.MjData(model) for _ in range(2)], state0,
                             np.repeat(controls, fs, axis=1))
    replayed_qpos = state[:, -1, 1:1 + model.nq]  # FULLPHYSICS state: time, then qpos
    np.testing.assert_allclose(replayed_qpos, final_qpos, rtol=0, atol=1e-9)
