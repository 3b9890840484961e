"""The fast MuJoCo backend against gymnasium: same seeds, same actions -> same episode."""

import numpy as np
import pytest

from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec
from nsbench.envs.vec_gym import GymVecEnv
from nsbench.envs.vec_mujoco import MuJoCoVecEnv

TASKS = {
    "InvertedPendulum-v5": ("joint_positions", "pole_tip_xz", {"pole_lengths": [0.6]}),
    "InvertedDoublePendulum-v5": ("joint_positions", "pole_tip_xz", {"pole_lengths": [0.6, 0.6]}),
    "HalfCheetah-v5": ("forward_offset_xz", "root_xz", {}),
    "Hopper-v5": ("forward_offset_xz", "root_xz", {}),
    "Walker2d-v5": ("forward_offset_xz", "root_xz", {}),
    "NSBenchPointMaze-v0": ("position_xy", "root_xy", {}),
}


def spec(gym_id):
    bc, trace, args = TASKS[gym_id]
    return TaskSpec(gym_id, gym_id, 1000, bc, trace, args)


def step_both(gym_id, steps, members=3, scale=0.3):
    task = spec(gym_id)
    ref, fast = GymVecEnv(task, members), MuJoCoVecEnv(task, members)
    seeds = [11, 12, 13][:members]
    np.testing.assert_allclose(fast.reset(seeds), ref.reset(seeds), rtol=0, atol=1e-12)
    rng = np.random.default_rng(0)
    idx = np.arange(members)
    for t in range(steps):
        a = np.clip(rng.normal(scale=scale, size=(members, len(ref.act_low))), ref.act_low, ref.act_high)
        o_ref, r_ref, d_ref = ref.step(idx, a)
        o_fast, r_fast, d_fast = fast.step(idx, a)
        np.testing.assert_allclose(o_fast, o_ref, rtol=1e-10, atol=1e-10, err_msg=f"obs, step {t}")
        np.testing.assert_allclose(r_fast, r_ref, rtol=1e-10, atol=1e-10, err_msg=f"reward, step {t}")
        np.testing.assert_array_equal(d_fast, d_ref, err_msg=f"terminated, step {t}")
        np.testing.assert_allclose(fast.qpos(idx), ref.qpos(idx), rtol=0, atol=1e-12)


@pytest.mark.parametrize("gym_id", sorted(TASKS))
def test_step_parity_short(gym_id):
    step_both(gym_id, 60)


@pytest.mark.slow
@pytest.mark.parametrize("gym_id", sorted(TASKS))
def test_step_parity_full_episode(gym_id):
    step_both(gym_id, 1000)


@pytest.mark.parametrize("gym_id", sorted(TASKS))
def test_evaluator_parity_returns_and_behaviours(gym_id):
    task = spec(gym_id)
    ref = PopulationEvaluator(task, behavior_length=10, horizon=80, backend="gym")
    fast = PopulationEvaluator(task, behavior_length=10, horizon=80, backend="mujoco")
    params = np.random.default_rng(1).normal(scale=0.3, size=(5, ref.policy.n_params))
    a, b = ref.run(params, [1, 2, 3, 4, 5]), fast.run(params, [1, 2, 3, 4, 5])
    np.testing.assert_allclose(b.returns, a.returns, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(b.behaviors, a.behaviors, rtol=1e-8, atol=1e-8)
    np.testing.assert_array_equal(b.steps, a.steps)
    np.testing.assert_allclose(b.traces, a.traces, rtol=1e-8, atol=1e-8)


def test_the_members_states_replay_each_members_episode_elsewhere():
    """MuJoCoVecEnv.state (the bench's floor replays members from it): each row, loaded into a
    plain MjData, steps on exactly as that member does in the batch."""
    import mujoco

    task = spec("Hopper-v5")
    fast = MuJoCoVecEnv(task, 3)
    fast.reset([1, 2, 3])
    rng = np.random.default_rng(2)
    idx = np.arange(3)
    fast.step(idx, rng.uniform(-1, 1, size=(3, 3)))
    rows = fast.state()
    assert rows.shape == (3, mujoco.mj_stateSize(fast.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    actions = rng.uniform(-1, 1, size=(3, 3))
    fast.step(idx, actions)
    for i in range(3):
        data = mujoco.MjData(fast.model)
        mujoco.mj_setState(fast.model, data, rows[i], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        data.ctrl[:] = actions[i]
        mujoco.mj_step(fast.model, data, nstep=fast.frame_skip)
        np.testing.assert_allclose(data.qpos, fast.qpos(idx)[i], rtol=0, atol=1e-12)
    time_only = fast.state(mujoco.mjtState.mjSTATE_TIME)
    assert time_only.shape == (3, 1) and np.all(time_only > 0)


def test_which_tasks_the_fast_backend_takes_and_what_it_says_of_the_others():
    from nsbench.envs.vec_mujoco import supports

    assert supports(spec("Hopper-v5"))
    assert supports(TaskSpec("hopper", "Hopper-v5", 1000, "forward_offset_xz", "root_xz",
                             kwargs={"terminate_when_unhealthy": False}))
    odd = TaskSpec("hopper", "Hopper-v5", 1000, "forward_offset_xz", "root_xz", kwargs={"healthy_z_range": [0.5, 2]})
    assert supports(spec("Walker2d-v5"))
    assert not supports(odd) and not supports(TaskSpec("s", "Swimmer-v5", 1000, "forward_offset_xz", "root_xz"))
    with pytest.raises(ValueError, match=r"^env.gym_id='Swimmer-v5' \(kwargs \{\}\): the mujoco backend supports "
                                         r"InvertedPendulum-v5, InvertedDoublePendulum-v5, HalfCheetah-v5, Hopper-v5, "
                                         r"Walker2d-v5, NSBenchPointMaze-v0 with default kwargs"):
        MuJoCoVecEnv(TaskSpec("s", "Swimmer-v5", 1000, "forward_offset_xz", "root_xz"))


def test_resetting_fewer_members_than_the_batch_holds_gives_theirs_alone():
    task = spec("InvertedDoublePendulum-v5")
    big, small = MuJoCoVecEnv(task, 4), MuJoCoVecEnv(task)
    assert small.members == 1
    big.reset([1, 2, 3, 4])
    obs = big.reset([5, 6])
    assert big.members == 4 and obs.shape == (2, big.obs_dim)
    np.testing.assert_array_equal(obs[1], small.reset([6])[0])


def test_a_reset_of_more_members_than_the_batch_holds_grows_it():
    """An env made for 2 members and reset with 5 seeds steps 5, as one made for 5 does."""
    task = spec("Hopper-v5")
    grown, made = MuJoCoVecEnv(task, 2), MuJoCoVecEnv(task, 5)
    np.testing.assert_array_equal(grown.reset([4, 5, 6, 7, 8]), made.reset([4, 5, 6, 7, 8]))
    assert grown.members == 5
    actions = np.random.default_rng(0).uniform(-1, 1, size=(5, 3))
    for a, b in zip(grown.step(np.arange(5), actions), made.step(np.arange(5), actions)):
        np.testing.assert_array_equal(a, b)


def test_a_batch_steps_on_one_thread_and_passes_no_index_list_while_every_member_runs():
    """Speed, not numbers (an index list of every row gives the same rows): a worker's batch is
    single-threaded, the worker processes being the parallelism, and resets and steps of every row
    pass None, the batch's path without an index list; a subset passes its own indices."""
    import mujoco

    env = MuJoCoVecEnv(spec("Hopper-v5"), 3)
    assert env.batch.nthread == 1
    calls, real = [], env.batch

    class Spy:
        def __getattr__(self, name):
            attr = getattr(real, name)
            if name not in ("reset", "forward", "step"):
                return attr

            def call(*args, **kwargs):
                calls.append((name, [None if a is None else np.asarray(a).tolist() for a in args], kwargs))
                return attr(*args, **kwargs)
            return call

    env.batch = Spy()
    env.reset([1, 2, 3])
    env.step(np.arange(3), np.zeros((3, 3)))
    env.step(np.array([0, 2]), np.zeros((2, 3)))
    env.reset([4, 5])
    none, steps = {"stage": mujoco.mjtStage.mjSTAGE_NONE}, {"nstep": env.frame_skip}
    assert calls == [("reset", [None], none), ("forward", [None], {}), ("step", [None], steps),
                     ("step", [[0, 2]], steps), ("reset", [[0, 1]], none), ("forward", [[0, 1]], {})]
