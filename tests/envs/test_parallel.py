"""Evaluation workers: identical results for any split, and a dead worker replaced with its
members recomputed."""

import os
import signal
import time

import numpy as np
import pytest

from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.parallel import ParallelEvaluator, WorkerLost
from nsbench.envs.tasks import TaskSpec

TASK = TaskSpec("hc", "HalfCheetah-v5", 30, "forward_offset_xz", "root_xz")


def _kill(ev, w):
    os.kill(ev.procs[w].pid, signal.SIGKILL)
    ev.procs[w].join(timeout=5)


def test_a_killed_worker_is_replaced_and_its_members_recomputed(caplog):
    params = np.random.default_rng(0).normal(scale=0.3, size=(6, PopulationEvaluator(TASK, 5).policy.n_params))
    alone = PopulationEvaluator(TASK, 5).run(params, np.arange(6))
    ev = ParallelEvaluator(TASK, workers=2, behavior_length=5)
    try:
        dead = ev.procs[1].pid
        _kill(ev, 1)
        with caplog.at_level("WARNING", logger="nsbench"):
            out = ev.run(params, np.arange(6), generation=181)
        assert f"worker 1 (pid {dead}) died: signal 9 (SIGKILL); restarted, generation 181 recomputed" in caplog.text
        np.testing.assert_array_equal(out.returns, alone.returns)
        np.testing.assert_array_equal(out.behaviors, alone.behaviors)
        assert ev.procs[1].pid != dead and ev.procs[1].is_alive()
    finally:
        ev.close()


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGUSR2])
def test_a_stop_signal_to_the_process_group_leaves_the_forkserver_and_the_workers_running(stop):
    """kill -TERM -PGID (SLURM, the tests' Ctrl-C), and submitit's USR2 that SLURM sends to every
    process of the job step, reach the forkserver and the workers too; had one died, every worker
    would read as dead (or one be lost) mid-generation. The run decides when to stop."""
    from multiprocessing import forkserver

    params = np.random.default_rng(0).normal(scale=0.3, size=(6, PopulationEvaluator(TASK, 5).policy.n_params))
    alone = PopulationEvaluator(TASK, 5).run(params, np.arange(6))
    ev = ParallelEvaluator(TASK, workers=2, behavior_length=5)
    try:
        server = forkserver._forkserver._forkserver_pid
        workers = [p.pid for p in ev.procs]
        for pid in (server, *workers):
            os.kill(pid, stop)
        time.sleep(0.3)
        os.kill(server, 0)  # still there (raises ProcessLookupError if not)
        out = ev.run(params, np.arange(6))
        np.testing.assert_array_equal(out.returns, alone.returns)
        assert [p.pid for p in ev.procs] == workers and all(p.is_alive() for p in ev.procs)  # none replaced
    finally:
        ev.close()


def test_repeated_deaths_stop_with_one_line_naming_worker_signal_and_generation():
    ev = ParallelEvaluator(TASK, workers=1, behavior_length=5)
    try:
        pid = ev.procs[0].pid
        _kill(ev, 0)
        with pytest.raises(WorkerLost) as err:
            ev._replace(0, 3, 181)
        assert str(err.value) == f"worker 0 (pid {pid}) died: signal 9 (SIGKILL), 3 worker deaths in generation 181"
    finally:
        ev.close()


def test_kept_joint_positions_are_the_episode_the_bc_was_sampled_from():
    """keep_qpos returns every step's qpos, a finished member holding its last position; the BC
    at each sample step is read from those same positions; any worker split gives the same."""
    task = TaskSpec("ip", "InvertedPendulum-v5", 40, "joint_positions", "pole_tip_xz", {"pole_lengths": [0.6]})
    local = PopulationEvaluator(task, behavior_length=5)
    rng = np.random.default_rng(0)
    params = rng.normal(scale=0.5, size=(5, local.policy.n_params))
    seeds = np.arange(5)
    out = local.run(params, seeds, keep_qpos=True)
    assert out.qpos.shape == (5, 41, local.vec.model.nq)
    assert (out.steps < 40).any(), "some member should fall early (the hold-last case)"
    for i, t in enumerate(out.steps):
        np.testing.assert_array_equal(out.qpos[i, t:], np.repeat(out.qpos[i, t : t + 1], 41 - t, axis=0))
        at = np.minimum(local.samples, t)  # a fallen member's later samples are its last position
        np.testing.assert_array_equal(out.behaviors[i].reshape(5, -1), out.qpos[i, at])
    assert local.run(params, seeds).qpos is None  # nothing kept unless asked for
    par = ParallelEvaluator(task, workers=2, behavior_length=5)
    try:
        np.testing.assert_array_equal(par.run(params, seeds, keep_qpos=True).qpos, out.qpos)
    finally:
        par.close()
