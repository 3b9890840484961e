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


def test_authors_episode_sampling_as_get_equi_spaced_points():
    """core_components/utility.py get_equi_spaced_points over objective.py's trajectory (the
    states after steps 1..T-1) at 612a1c7: stride ceil((T-1)/L), last left out, front-padded."""
    from nsbench.envs.behaviors import episode_sample_steps

    assert episode_sample_steps(11, 4).tolist() == [1, 1, 4, 7]    # n=10, stride 3: [0, 3, 6] padded
    assert episode_sample_steps(101, 50).tolist() == list(range(1, 100, 2))
    assert episode_sample_steps(2, 3).tolist() == [1, 1, 1]
    assert episode_sample_steps(1, 3).tolist() == [0, 0, 0]        # empty trajectory: a BC of zeros


def test_authors_bcs_from_mujoco_kinematics():
    """environments/behaviors.py get_behavoir_characteristic at 612a1c7: locomotion, the squared
    offset of the mass-weighted centre of mass (x clipped at the start); pendulums, get_body_com
    (body origins) of cart and poles."""
    from nsbench.envs.kinematics import Kinematics

    hop = PopulationEvaluator(TaskSpec("h", "Hopper-v5", 20, "forward_offset_xz"), behavior_length=4,
                              characteristic="authors")
    bc, kin = hop.bc, hop.kin
    q0 = hop.vec.init_qpos[None, :].copy()
    start = bc.start(q0, kin)
    fwd, back = q0.copy(), q0.copy()
    fwd[0, 0] += 0.5
    back[0, 0] -= 0.5
    np.testing.assert_allclose(bc.at(fwd, start, kin), [[0.25, 0.0]], atol=1e-12)  # every body moved 0.5
    np.testing.assert_allclose(bc.at(back, start, kin), [[0.0, 0.0]], atol=1e-12)  # backwards: clipped
    idp = PopulationEvaluator(TaskSpec("i", "InvertedDoublePendulum-v5", 20, "joint_positions"), behavior_length=4,
                              characteristic="authors")
    q = np.array([[0.3, 0.5, -0.2]])
    out = idp.bc.at(q, None, Kinematics(idp.vec.model))
    assert idp.bc_dim == 6 and out.shape == (1, 6)
    np.testing.assert_allclose(out[0, [0, 2]], [0.3, 0.3], atol=1e-9)     # cart, and the first hinge on it
    np.testing.assert_allclose(out[0, 4], 0.3 + 0.6 * np.sin(0.5), atol=1e-9)  # pole2's origin: pole1's tip
    np.testing.assert_allclose(out[0, [1, 3, 5]], 0.0, atol=1e-12)


def test_early_stop_return_ends_episodes_and_the_authors_sampling_gives_l_points():
    task = TaskSpec("ip", "InvertedPendulum-v5", 50, "joint_positions")
    ev = PopulationEvaluator(task, behavior_length=5, early_stop_return=3.0, sampling="episode",
                             characteristic="authors")
    out = ev.run(np.zeros((3, ev.policy.n_params)), [1, 2, 3])
    assert out.steps.tolist() == [3, 3, 3] and out.returns.tolist() == [3.0, 3.0, 3.0]
    assert out.behaviors.shape == (3, 5 * 4)


def test_a_registered_bc_and_trace_are_what_the_evaluator_and_plots_read():
    """What a user's own BC (docs/manual/extending.md) gets: its function, dimension, start,
    kinematic flag, slide axes and labels, padded to one per dimension."""
    from nsbench.envs import behaviors

    model = IP.make().unwrapped.model
    try:
        @behaviors.register_bc("test_first_two", dim=lambda m: 3, labels=lambda m: ["cart"], slides="x")
        def first_two(qpos, start):
            return qpos[..., :2]

        @behaviors.register_trace("test_trace", labels=("u", "v"))
        def trace(qpos):
            return qpos[..., :2]

        bc = BC_FUNCTIONS["test_first_two"]
        assert bc.fn is first_two and bc.dim(model) == 3 and bc.kinematic is False and bc.slides == "x"
        assert bc.labels(model) == ["cart", "BC dim 1", "BC dim 2"]
        assert bc.start(np.zeros((2, 2))) is None  # no start: the BC needs none
        assert behaviors.TRACE_FUNCTIONS["test_trace"] is trace and behaviors.TRACE_LABELS["test_trace"] == ("u", "v")
        plain = behaviors.BehaviorFn(first_two, lambda m: 2)
        assert plain.labels(model) == ["BC dim 0", "BC dim 1"] and plain.problem(model) is None
        assert plain.at(np.arange(4.0)[None], None).tolist() == [[0.0, 1.0]]  # not kinematic: fn(qpos, start)

        @behaviors.register_bc("test_from_start", dim=lambda m: 1, start=lambda qpos: qpos[..., :1].copy())
        def from_start(qpos, start):
            return qpos[..., :1] - start

        started = BC_FUNCTIONS["test_from_start"]
        begin = started.start(np.array([[2.0, 5.0]]))
        assert begin.tolist() == [[2.0]] and started.at(np.array([[3.5, 0.0]]), begin).tolist() == [[1.5]]
    finally:
        BC_FUNCTIONS.pop("test_first_two", None)
        BC_FUNCTIONS.pop("test_from_start", None)
        behaviors.TRACE_FUNCTIONS.pop("test_trace", None)
        behaviors.TRACE_LABELS.pop("test_trace", None)


def test_joint_labels_name_slides_in_metres_and_hinges_in_radians():
    model = IP.make().unwrapped.model
    assert BC_FUNCTIONS["joint_positions"].labels(model) == ["slider position (m)", "hinge angle (rad)"]


def test_an_episode_too_short_for_a_trajectory_samples_step_zero_as_integers():
    from nsbench.envs.behaviors import episode_sample_steps

    got = episode_sample_steps(1, 4)
    assert got.tolist() == [0, 0, 0, 0] and np.issubdtype(got.dtype, np.integer)  # used as indices
    assert np.issubdtype(episode_sample_steps(50, 4).dtype, np.integer)


def test_pendulum_bodies_are_those_the_model_has():
    from nsbench.envs.behaviors import PENDULUM_BODIES, _pendulum_bodies

    single = _pendulum_bodies(IP.make().unwrapped.model)
    double = _pendulum_bodies(TaskSpec("idp", "InvertedDoublePendulum-v5", 1000, "joint_positions").make().unwrapped.model)
    assert set(single) < set(double) <= set(PENDULUM_BODIES) and len(double) == len(single) + 1


def _model(joints: str):
    import mujoco

    return mujoco.MjModel.from_xml_string(f"<mujoco><worldbody><body>{joints}<geom size='0.1'/></body>"
                                          "</worldbody></mujoco>")


def test_a_bc_reading_slide_joints_says_what_the_model_has_instead():
    bc = BC_FUNCTIONS["forward_offset_xz"]  # reads qpos[0:2] as slides along x and z
    hopper = TaskSpec("hopper", "Hopper-v5", 1000, "forward_offset_xz", "root_xz").make().unwrapped.model
    assert bc.problem(hopper) is None
    walker = TaskSpec("walker2d", "Walker2d-v5", 1000, "forward_offset_xz", "root_xz").make().unwrapped.model
    assert bc.problem(walker) is None
    assert bc.problem(IP.make().unwrapped.model) == ("reads qpos[0] a slide along x, qpos[1] a slide along z; this "
                                                    "model has qpos[0] slider: a slide along x, qpos[1] hinge: a "
                                                    "hinge along y")
    odd = _model("<joint type='slide' axis='1 1 0'/><joint name='up' type='slide' axis='0 0 1'/>")
    assert bc.problem(odd) == ("reads qpos[0] a slide along x, qpos[1] a slide along z; this model has qpos[0] "
                               "joint 0: a slide along (0.707107, 0.707107, 0), qpos[1] up: a "
                               "slide along z")
    free = _model("<freejoint name='root'/>")
    assert bc.problem(free).endswith("this model has qpos[0] root: a free")
    assert bc.problem(_model("")).endswith("this model has no joints")
    one = _model("<joint name='x' type='slide' axis='1 0 0'/>")
    assert bc.problem(one).endswith("this model has qpos[0] x: a slide along x")  # one slide of the two
    assert BC_FUNCTIONS["joint_positions"].problem(free) is None  # reads no slides: fits any model
