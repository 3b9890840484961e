"""Every task's termination rule in the fast backend against gymnasium's own, at states just
inside and just outside each limit. Random-action episodes rarely reach a limit while otherwise
healthy (a Hopper whose height limit moved from 0.7 to 0.8 passed every parity run), so each
limit is probed directly: gymnasium's step is run with its physics step disabled, so its
termination is judged at exactly the state set, as the kernel judges it."""

import gymnasium as gym
import numpy as np
import pytest

from nsbench.envs.vec_mujoco import KERNELS

EPS = 1e-6


def gym_terminated(env, qpos, qvel) -> bool:
    u = env.unwrapped
    u.set_state(qpos, qvel)
    u.do_simulation = lambda action, n_frames: None  # judge the state as set
    return bool(env.step(np.zeros(env.action_space.shape))[2])


def kernel_terminated(env, gym_id, qpos, qvel) -> bool:
    u = env.unwrapped
    u.set_state(qpos, qvel)  # mj_forward: the sites and constraint forces the kernel reads
    kernel = KERNELS[gym_id]()
    q, v = qpos[None], qvel[None]
    ex = np.r_[u.data.site_xpos[0], u.data.qfrc_constraint[0]][None] if kernel.extras else None
    obs = kernel.observe(q, v, ex)
    return bool(kernel.outcome(q, v, ex, q[:, 0], np.zeros((1, env.action_space.shape[0])), u.dt, obs)[1][0])


def states(gym_id, env):
    """(label, qpos, qvel) pairs at each side of each limit of the task's termination rule."""
    q0, v0 = env.unwrapped.init_qpos.copy(), env.unwrapped.init_qvel.copy()

    def at(label, qpos_changes=(), qvel_changes=()):
        q, v = q0.copy(), v0.copy()
        for i, x in qpos_changes:
            q[i] = x
        for i, x in qvel_changes:
            v[i] = x
        return label, q, v

    out = [at("initial state")]
    if gym_id == "Hopper-v5":  # healthy: 0.7 < z, -0.2 < angle < 0.2, |state[2:]| < 100
        for side in (-EPS, EPS):
            out += [at(f"z = 0.7{side:+g}", [(1, 0.7 + side)]),
                    at(f"angle = 0.2{side:+g}", [(2, 0.2 + side)]), at(f"angle = -0.2{side:+g}", [(2, -0.2 + side)]),
                    at(f"qpos[3] = 100{side:+g}", [(3, 100 + side)]), at(f"qvel[4] = -100{side:+g}", (), [(4, -100 + side)])]
        # exactly at each limit (every limit is strict in gymnasium), and z beyond any height
        out += [at("z = 0.7", [(1, 0.7)]), at("angle = 0.2", [(2, 0.2)]), at("angle = -0.2", [(2, -0.2)]),
                at("qpos[3] = 100", [(3, 100.0)]), at("qvel[4] = -100", (), [(4, -100.0)]), at("z = inf", [(1, np.inf)])]
    elif gym_id == "Walker2d-v5":  # healthy: 0.8 < z < 2, -1 < angle < 1, nothing else bounded
        for side in (-EPS, EPS):
            out += [at(f"z = 0.8{side:+g}", [(1, 0.8 + side)]), at(f"z = 2{side:+g}", [(1, 2.0 + side)]),
                    at(f"angle = 1{side:+g}", [(2, 1.0 + side)]), at(f"angle = -1{side:+g}", [(2, -1.0 + side)])]
        out += [at("z = 0.8", [(1, 0.8)]), at("z = 2", [(1, 2.0)]), at("angle = 1", [(2, 1.0)]),
                at("angle = -1", [(2, -1.0)]), at("qpos[3] = 1000", [(3, 1000.0)]),
                at("qvel[4] = -1000", (), [(4, -1000.0)])]
    elif gym_id == "InvertedPendulum-v5":  # |pole angle| <= 0.2, finite observation
        for side in (-EPS, EPS):
            out += [at(f"angle = 0.2{side:+g}", [(1, 0.2 + side)]), at(f"angle = -0.2{side:+g}", [(1, -0.2 + side)])]
        out.append(at("velocity not finite", (), [(1, np.nan)]))
    elif gym_id == "InvertedDoublePendulum-v5":  # the tip's height y <= 1 terminates
        def height(theta):
            env.unwrapped.set_state(q0 + np.r_[0.0, theta, 0.0], v0)
            return env.unwrapped.data.site_xpos[0][2]

        lo, hi = 0.0, np.pi / 2  # bisect the hinge angle at which the tip is at height 1
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if height(mid) > 1 else (lo, mid)
        for side in (-1e-4, 1e-4):
            out.append(at(f"tip height 1 ({side:+g} rad)", [(1, q0[1] + lo + side)]))
        out += [at(f"hinge at {a:.2f} rad", [(1, a)]) for a in np.linspace(-1.5, 1.5, 13)]
    return out


TERMINATING = ["InvertedPendulum-v5", "InvertedDoublePendulum-v5", "Hopper-v5", "Walker2d-v5"]


@pytest.mark.parametrize("gym_id", TERMINATING)
def test_termination_matches_gymnasium_on_both_sides_of_every_limit(gym_id):
    env = _reset(gym_id)
    cases = states(gym_id, env)
    verdicts = []
    for label, q, v in cases:
        ref = gym_terminated(_reset(gym_id), q, v)
        assert kernel_terminated(env, gym_id, q, v) == ref, f"{gym_id}: {label}: gymnasium says terminated={ref}"
        verdicts.append(ref)
    assert any(verdicts) and not all(verdicts)  # the probes do straddle the limits


def _reset(gym_id):
    env = gym.make(gym_id, disable_env_checker=True)  # the probes are outside the observation space on purpose
    env.reset(seed=0)
    return env


def test_the_probes_straddle_hoppers_height_limit():
    env = _reset("Hopper-v5")
    by_label = {label: (q, v) for label, q, v in states("Hopper-v5", env)}
    assert gym_terminated(_reset("Hopper-v5"), *by_label["z = 0.7-1e-06"])
    assert not gym_terminated(_reset("Hopper-v5"), *by_label["z = 0.7+1e-06"])


def test_the_double_pendulums_tip_at_exactly_height_one_terminates_as_gymnasium_says():
    """inverted_double_pendulum_v5.py: terminated = bool(y <= 1), with y the tip site's height;
    no physical state lands on 1.0 exactly, so the kernel is handed the tip's height directly."""
    kernel = KERNELS["InvertedDoublePendulum-v5"]()
    q, v = np.zeros((3, 3)), np.zeros((3, 3))
    ex = np.array([[0.0, 0.0, y, 0.0] for y in (1.0 - 1e-12, 1.0, 1.0 + 1e-12)])
    reward, term = kernel.outcome(q, v, ex, q[:, 0], np.zeros((3, 1)), 0.05, None)
    assert term.tolist() == [True, True, False]
    np.testing.assert_allclose(reward, [-1.0, -1.0, 9.0], atol=1e-9)  # the alive bonus only while healthy


def test_the_pendulums_limits_are_judged_per_member_and_strictly_beyond_0_2():
    """inverted_pendulum_v5.py: terminated = not isfinite(obs).all() or |obs[1]| > 0.2, per member."""
    kernel = KERNELS["InvertedPendulum-v5"]()
    obs = np.array([[0.0, 0.2, 0.0, 0.0], [0.0, -0.2, 0.0, 0.0], [0.0, 0.2 + 1e-12, 0.0, 0.0],
                    [0.0, 0.0, np.nan, 0.0], [0.0, 0.0, 0.0, 0.0]])
    q = np.zeros((5, 2))
    _, term = kernel.outcome(q, q, None, q[:, 0], np.zeros((5, 1)), 0.04, obs)
    assert term.tolist() == [False, False, True, True, False]  # a NaN ends its own member's episode only


def test_hoppers_health_is_judged_per_member_and_its_velocities_observed_clipped_at_10():
    kernel = KERNELS["Hopper-v5"]()
    q = np.zeros((2, 6))
    q[:, 1] = 1.25
    v = np.zeros((2, 6))
    v[1, 3] = 150.0  # the second member's state leaves [-100, 100]
    _, term = kernel.outcome(q, v, None, q[:, 0], np.zeros((2, 3)), 0.008, None)
    assert term.tolist() == [False, True]
    v = np.array([[-20.0, -10.5, -10.0, 9.5, 10.5, 20.0]])
    np.testing.assert_array_equal(kernel.observe(np.zeros((1, 6)), v, None)[0, 5:], [-10, -10, -10, 9.5, 10, 10])


def test_walkers_health_is_judged_per_member_and_its_velocities_observed_clipped_at_10():
    kernel = KERNELS["Walker2d-v5"]()
    q = np.zeros((3, 9))
    q[:, 1] = [1.25, 1.25, 2.5]
    q[1, 2] = -1.5  # the second member leans too far, the third stands too tall
    v = np.array([[-20.0, -10.5, -10.0, 9.5, 10.5, 20.0, 0.0, 0.0, 0.0]] * 3)
    reward, term = kernel.outcome(q, v, None, q[:, 0], np.zeros((3, 6)), 0.008, None)
    assert term.tolist() == [False, True, True]
    np.testing.assert_allclose(reward, [1.0, 0.0, 0.0])  # the alive bonus only while healthy
    np.testing.assert_array_equal(kernel.observe(q, v, None)[0, 8:14], [-10, -10, -10, 9.5, 10, 10])
    _, never = KERNELS["Walker2d-v5"](terminate_when_unhealthy=False).outcome(q, v, None, q[:, 0],
                                                                                np.zeros((3, 6)), 0.008, None)
    assert never.dtype == bool and never.tolist() == [False, False, False]


def test_a_hopper_that_never_terminates_says_so_for_every_member():
    kernel = KERNELS["Hopper-v5"](terminate_when_unhealthy=False)
    q = np.zeros((3, 6))  # z = 0: unhealthy, yet no episode ends
    _, term = kernel.outcome(q, np.zeros((3, 6)), None, q[:, 0], np.zeros((3, 3)), 0.008, None)
    assert term.dtype == bool and term.tolist() == [False, False, False]


def test_a_planar_walker_without_its_own_health_rule_says_so():
    from nsbench.envs.vec_mujoco import PlanarWalker

    class Stilt(PlanarWalker):
        pass

    with pytest.raises(NotImplementedError, match=r"^Stilt states no health rule: a PlanarWalker task defines healthy\(\)$"):
        Stilt().outcome(np.zeros((1, 3)), np.zeros((1, 3)), None, np.zeros(1), np.zeros((1, 1)), 0.01, None)


class _Spy:
    """numpy, noting each name asked of it: a kernel given xp= must compute its rule with it (the
    GPU backend passes jax.numpy, under which a numpy call inside jit fails)."""

    def __init__(self):
        self.used = set()

    def __getattr__(self, name):
        self.used.add(name)
        return getattr(np, name)


@pytest.mark.parametrize("gym_id", ["Hopper-v5", "InvertedDoublePendulum-v5", "HalfCheetah-v5"])
def test_each_kernels_outcome_computes_with_the_array_module_it_is_given(gym_id):
    env = gym.make(gym_id)
    env.reset(seed=0)
    u = env.unwrapped
    kernel = KERNELS[gym_id]()
    q, v = u.data.qpos.copy()[None], u.data.qvel.copy()[None]
    ex = np.r_[u.data.site_xpos[0], u.data.qfrc_constraint[0]][None] if kernel.extras else None
    act = np.full((1, env.action_space.shape[0]), 0.3)
    spy = _Spy()
    with_spy = kernel.outcome(q, v, ex, q[:, 0] - 0.01, act, u.dt, kernel.observe(q, v, ex), xp=spy)
    plain = kernel.outcome(q, v, ex, q[:, 0] - 0.01, act, u.dt, kernel.observe(q, v, ex))
    for a, b in zip(with_spy, plain):
        np.testing.assert_array_equal(a, b)
    assert spy.used >= {"Hopper-v5": {"sum", "square", "concatenate", "all"},  # its health rule reads xp too
                        "InvertedDoublePendulum-v5": {"where"}, "HalfCheetah-v5": {"sum", "square"}}[gym_id]


def test_the_maze_kernel_hands_its_array_module_to_the_outcome():
    """backend=mjx steps the maze with jax.numpy inside jit: the kernel must pass its xp on,
    or the reward would be computed by numpy on traced arrays (here: un-jitted, a numpy result)."""
    jax = pytest.importorskip("jax")
    jnp = jax.numpy
    q = jnp.array([[0.0, 0.0], [1.0, 1.0]])
    reward, reached = KERNELS["NSBenchPointMaze-v0"]().outcome(q, q, None, None, None, 0.01, None, xp=jnp)
    assert isinstance(reward, jax.Array) and isinstance(reached, jax.Array)
