"""The MJX backend against the C physics (backend=mujoco), on whatever JAX backend runs the
test: JAX's CPU backend in `make test`, a GPU in scripts/gpu_check.sh (step b).

MJX computes in float32 and the C physics in float64, so the question is how far apart they
may drift. Per control step, float32 rounds at about 1e-7 relative; how much that grows is the
task's own sensitivity, the same for any perturbation of that size. So each tolerance below is
a measured deviation with a margin of about 10x, and for HalfCheetah, whose contacts make it
chaotic, the episode test compares MJX's deviation with the C physics' deviation from itself
when only its reset state is rounded to float32: MJX may not drift further than the physics
itself does from a float32-sized nudge.
"""

import os

import numpy as np
import pytest

if os.environ.get("NSBENCH_REQUIRE_MJX") == "1":  # scripts/gpu_check.sh: a missing package fails, never skips
    import mujoco.mjx  # noqa: F401
else:
    pytest.importorskip("mujoco.mjx", reason="backend=mjx needs the gpu extra")

import jax  # noqa: E402

from nsbench.envs import vec_mujoco  # noqa: E402
from nsbench.envs.eval_mjx import MJXEvaluator  # noqa: E402
from nsbench.envs.evaluator import PopulationEvaluator  # noqa: E402
from nsbench.envs.vec_mjx import MJXVecEnv  # noqa: E402
from tests.envs.test_vec_mujoco_parity import spec  # noqa: E402

# max |obs| and |reward| deviation over 60 steps of random actions, per JAX backend.
# cpu: about 10x the measured one (InvertedPendulum 3.7e-5, InvertedDoublePendulum 1.5e-2 on
#   velocities of up to 10, HalfCheetah 1.5e-3 when a foot strikes, Hopper 1.0e-5, Walker2d 2.4e-2
#   when its feet strike, the maze 1.9e-7).
# gpu: derived, not yet measured: 2x the cpu bounds. vec_mjx sets jax_default_matmul_precision to
#   highest, so no matmul runs as TF32 (whose 10-bit mantissa would round at 1e-3, not 1e-7); what
#   is left on a GPU is float32 with other summation orders and fused multiply-adds, rounding of
#   the same size as the CPU's, which each task's sensitivity amplifies as it does the CPU's. The
#   factor 2 allows for both roundings adding up; a GPU deviation beyond it is worth a look.
CPU_STEP_TOLERANCE = {"InvertedPendulum-v5": 4e-4, "InvertedDoublePendulum-v5": 0.15, "HalfCheetah-v5": 0.015,
                      "Hopper-v5": 1e-4, "Walker2d-v5": 0.25, "NSBenchPointMaze-v0": 2e-6}
STEP_TOLERANCE = {"cpu": CPU_STEP_TOLERANCE, "gpu": {k: 2 * v for k, v in CPU_STEP_TOLERANCE.items()}}
# whole episodes (not HalfCheetah, judged against its own chaos): returns' rtol, atol; behaviours' atol
EPISODE_TOLERANCE = {"cpu": (1e-4, 1e-3, 1e-4), "gpu": (2e-4, 2e-3, 2e-4)}  # cpu: measured at most 4e-6 relative


def backend_kind() -> str:
    """Which tolerances apply here: JAX's backend, "cpu" or (any accelerator) "gpu"."""
    return "cpu" if jax.default_backend() == "cpu" else "gpu"


@pytest.mark.parametrize("gym_id", sorted(CPU_STEP_TOLERANCE))
def test_steps_match_the_c_physics_from_the_same_resets_and_actions(gym_id):
    task, members = spec(gym_id), 3
    ref, mjx = vec_mujoco.MuJoCoVecEnv(task, members), MJXVecEnv(task, members)
    seeds, idx, tol = [11, 12, 13], np.arange(members), STEP_TOLERANCE[backend_kind()][gym_id]
    np.testing.assert_allclose(mjx.reset(seeds), ref.reset(seeds), rtol=0, atol=1e-6)
    rng = np.random.default_rng(0)
    for t in range(60):
        a = np.clip(rng.normal(scale=0.3, size=(members, len(ref.act_low))), ref.act_low, ref.act_high)
        (o_ref, r_ref, d_ref), (o, r, d) = ref.step(idx, a), mjx.step(idx, a)
        np.testing.assert_allclose(o, o_ref, rtol=0, atol=tol, err_msg=f"obs, step {t}")
        np.testing.assert_allclose(r, r_ref, rtol=0, atol=tol, err_msg=f"reward, step {t}")
        np.testing.assert_array_equal(d, d_ref, err_msg=f"terminated, step {t}")


def _rounded_resets(monkeypatch, kernel):
    """The C physics with its reset state rounded to float32: the size of MJX's own rounding."""
    noise = kernel.reset_noise

    def rounded(self, rng, q, v):
        return tuple(x.astype(np.float32).astype(np.float64) for x in noise(self, rng, q, v))
    monkeypatch.setattr(kernel, "reset_noise", rounded)


@pytest.mark.parametrize("gym_id", ["InvertedPendulum-v5", "InvertedDoublePendulum-v5", "Hopper-v5", "HalfCheetah-v5",
                                    "Walker2d-v5"])
def test_whole_episodes_of_twenty_random_policies(gym_id, monkeypatch):
    task = spec(gym_id)
    ref = PopulationEvaluator(task, behavior_length=10, backend="mujoco")
    mjx = MJXEvaluator(task, behavior_length=10)
    params = np.stack([ref.policy.init_params(np.random.default_rng(s)) for s in range(20)])
    seeds = list(range(100, 120))
    a, b = ref.run(params, seeds), mjx.run(params, seeds)
    np.testing.assert_array_equal(b.steps, a.steps)  # every termination at the same step
    gap = np.abs(b.returns - a.returns)
    if gym_id != "HalfCheetah-v5":
        rtol, atol, behaviors_atol = EPISODE_TOLERANCE[backend_kind()]
        np.testing.assert_allclose(b.returns, a.returns, rtol=rtol, atol=atol)
        np.testing.assert_allclose(b.behaviors, a.behaviors, rtol=0, atol=behaviors_atol)
        return
    _rounded_resets(monkeypatch, vec_mujoco.HalfCheetahV5)
    nudged = ref.run(params, seeds)
    chaos = np.abs(nudged.returns - a.returns)
    assert np.median(gap) <= 10 * np.median(chaos) + 1e-3, (np.median(gap), np.median(chaos))
    assert gap.max() <= 0.05 * np.abs(a.returns).max(), gap.max()
    assert abs(b.returns.mean() - a.returns.mean()) <= 0.01 * abs(a.returns.mean())


def test_every_option_matches_the_cpu_evaluator():
    """Stochastic policy (one member on its mean action), observation normalisation and its sums,
    the authors' BC over their episode sampling, an early-stop return and the kept qpos."""
    task = spec("InvertedPendulum-v5")
    kw = dict(behavior_length=5, horizon=200, stochastic=True, characteristic="authors", sampling="episode",
              early_stop_return=15.0)
    ref, mjx = PopulationEvaluator(task, backend="mujoco", **kw), MJXEvaluator(task, **kw)
    params = np.stack([ref.policy.init_params(np.random.default_rng(s)) for s in range(6)])
    norm = (np.full(ref.vec.obs_dim, 0.01), np.full(ref.vec.obs_dim, 0.5))
    args = dict(noise_seeds=[5, 6, 7, 8, 9, -1], obs_norm=norm, track_obs=True, keep_qpos=True)
    a, b = ref.run(params, list(range(6)), **args), mjx.run(params, list(range(6)), **args)
    np.testing.assert_array_equal(b.steps, a.steps)
    assert a.returns.max() == 15.0  # the early stop was reached, so it was tested
    np.testing.assert_allclose(b.returns, a.returns, atol=1e-6)
    np.testing.assert_array_equal(b.obs_count, a.obs_count)
    for name in ("behaviors", "obs_sum", "obs_sumsq", "qpos"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-4, atol=1e-4, err_msg=name)
    np.testing.assert_allclose(b.traces, a.traces, atol=1e-4)


def test_without_the_extra_backend_mjx_fails_with_one_line_naming_it(monkeypatch):
    import sys

    from nsbench.run import build
    from tests.helpers import smoke_config

    monkeypatch.setitem(sys.modules, "jax", None)  # as if jax were not installed
    with pytest.raises(ValueError, match=r'backend=mjx needs the gpu extra .*pip install -e "\.\[gpu\]"'):
        build.make_evaluator(smoke_config(backend="mjx", env="inverted_pendulum"))


def test_the_tolerances_are_named_per_backend_and_the_gpu_bounds_are_twice_the_cpus():
    assert STEP_TOLERANCE.keys() == EPISODE_TOLERANCE.keys() == {"cpu", "gpu"}
    assert all(STEP_TOLERANCE["gpu"][k] == 2 * v for k, v in STEP_TOLERANCE["cpu"].items())
    assert backend_kind() == ("cpu" if jax.default_backend() == "cpu" else "gpu")
