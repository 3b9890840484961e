"""The deceptive maze (env=point_maze): the trap is a trap, the goal can be reached round it, and
the task reads like every other (reset noise from the seed, BC the x-y path)."""

import numpy as np

from nsbench.envs import point_maze
from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec
from nsbench.envs.vec_mujoco import MuJoCoVecEnv

TASK = TaskSpec("point_maze", "NSBenchPointMaze-v0", 250, "position_xy", "root_xy")
ROUTE = [(0.0, -3.2), (3.4, -3.2), (3.4, 5.0), (0.0, 5.0)]  # out of the cup, round its east wall


def drive(env, policy, steps=250):
    """Step one member with policy(obs) -> action; (positions, return, steps taken, reached)."""
    obs = env.reset([3])
    total, path = 0.0, [obs[0, :2].copy()]
    for t in range(1, steps + 1):
        obs, r, term = env.step(np.array([0]), policy(obs[0])[None, :])
        total += float(r[0])
        path.append(obs[0, :2].copy())
        if term[0]:
            return np.array(path), total, t, True
    return np.array(path), total, steps, False


def test_reset_noise_is_uniform_small_and_from_the_seed():
    env = MuJoCoVecEnv(TASK, 64)
    obs = env.reset(np.arange(64))
    assert np.abs(obs).max() <= point_maze.RESET_NOISE and obs.std() > 0.03
    np.testing.assert_array_equal(env.reset(np.arange(64)), obs)
    assert not np.array_equal(env.reset(np.arange(1, 65)), obs)


def test_heading_for_the_goal_ends_against_the_cup_wall():
    path, total, steps, reached = drive(MuJoCoVecEnv(TASK), lambda o: np.array([0.0, 1.0]))
    assert not reached and steps == 250 and total < 0
    assert path[:, 1].max() < 2.0  # stopped by the wall at y = 2.0 (its face), 3 m short of the goal
    assert np.linalg.norm(path[-1] - point_maze.GOAL) > 2.5


def test_the_way_round_the_cup_reaches_the_goal_and_ends_the_episode():
    todo = list(ROUTE)

    def waypoints(o):
        while len(todo) > 1 and np.linalg.norm(o[:2] - todo[0]) < 0.5:
            todo.pop(0)
        return np.clip(2.0 * (np.asarray(todo[0]) - o[:2]) - 1.0 * o[2:], -1, 1)

    path, total, steps, reached = drive(MuJoCoVecEnv(TASK), waypoints)
    assert reached and steps < 250 and total > 0  # a return above 0 means the goal was reached
    assert np.linalg.norm(path[-1] - point_maze.GOAL) < point_maze.GOAL_RADIUS
    assert path[:, 1].min() < -2.5  # it went away from the goal first


def test_bc_is_the_xy_path_and_its_last_point_where_the_episode_ended():
    ev = PopulationEvaluator(TASK, behavior_length=10)
    params = np.random.default_rng(0).normal(scale=0.5, size=(4, ev.policy.n_params))
    out = ev.run(params, np.arange(4), keep_qpos=True)
    bcs = out.behaviors.reshape(4, 10, 2)
    for i in range(4):
        np.testing.assert_array_equal(bcs[i], out.qpos[i, np.minimum(ev.samples, out.steps[i]), :2])
        np.testing.assert_array_equal(bcs[i, -1], out.qpos[i, out.steps[i], :2])
    assert ev.bc_labels == ["x (m)", "y (m)"]
