import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from nsbench.envs.behaviors import BC_FUNCTIONS, sample_steps
from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec

HOPPER = TaskSpec("hopper", "Hopper-v5", 1000, "forward_offset_xz", "root_xz")
IP = TaskSpec("inverted_pendulum", "InvertedPendulum-v5", 1000, "joint_positions", "pole_tip_xz",
              {"pole_lengths": [0.6]})


def test_sample_steps_cover_the_horizon():
    s = sample_steps(1000, 50)
    assert len(s) == 50 and s[-1] == 1000 and s[0] == 20 and np.all(np.diff(s) == 20)
    with pytest.raises(ValueError, match="behavior.length=1"):
        sample_steps(100, 1)
    with pytest.raises(ValueError, match="behavior.length=200"):
        sample_steps(100, 200)


def test_bc_has_length_l_and_holds_last_position_after_a_fall():
    ev = PopulationEvaluator(HOPPER, behavior_length=20, horizon=200)
    rng = np.random.default_rng(0)
    params = rng.normal(scale=2.0, size=(4, ev.policy.n_params))  # wild policies fall quickly
    out = ev.run(params, reset_seeds=[1, 2, 3, 4])
    assert out.behaviors.shape == (4, 40)
    bc = out.behaviors.reshape(4, 20, 2)
    fell = np.flatnonzero(out.steps < 200)
    assert len(fell) > 0
    for i in fell:
        first_after = np.searchsorted(ev.samples, out.steps[i])
        held = bc[i, first_after:]
        assert np.all(held == held[-1])  # the position at the fall, held to the end
    assert np.all(bc[:, :, 0] >= 0.0)    # backward offsets clipped


def test_backward_motion_is_clipped_to_zero():
    from nsbench.envs.behaviors import BC_FUNCTIONS

    bc = BC_FUNCTIONS["forward_offset_xz"]
    qpos = np.array([[0.5, 1.25, 0.0], [0.5, 1.25, 0.0]])
    start = bc.start(qpos)
    qpos[0, 0] -= 1.0
    qpos[1, 0] += 2.0
    qpos[1, 1] -= 0.5
    np.testing.assert_allclose(bc.fn(qpos, start), [[0.0, 0.0], [2.0, -0.5]])


def test_pole_tip_matches_the_model_site():
    env = TaskSpec("idp", "InvertedDoublePendulum-v5", 1000, "joint_positions").make()
    env.reset(seed=3)
    from nsbench.envs.behaviors import pole_tip_xz

    tip = pole_tip_xz(env.data.qpos[None], pole_lengths=(0.6, 0.6))[0]
    np.testing.assert_allclose(tip, env.data.site_xpos[0][[0, 2]], atol=1e-9)


def test_pendulum_bc_is_cart_and_pole():
    ev = PopulationEvaluator(IP, behavior_length=5, horizon=50)
    out = ev.run(np.zeros((1, ev.policy.n_params)), reset_seeds=[0])
    assert out.behaviors.shape == (1, 10)
    assert np.isfinite(out.traces).all()


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 2000), st.data())
def test_sample_steps_exactly_l_increasing_ending_at_horizon(horizon, data):
    length = data.draw(st.integers(2, horizon))
    s = sample_steps(horizon, length)
    assert len(s) == length and s[-1] == horizon and s[0] >= 1 and np.all(np.diff(s) > 0)


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, (5, 4), elements=finite), arrays(np.float64, (5, 4), elements=finite))
def test_forward_offset_never_negative_in_x(start_q, q):
    bc = BC_FUNCTIONS["forward_offset_xz"]
    out = bc.fn(q, bc.start(start_q))
    assert out.shape == (5, 2) and (out[:, 0] >= 0).all()
    np.testing.assert_allclose(out[:, 1], q[:, 1] - start_q[:, 1])
