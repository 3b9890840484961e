"""Evaluation workers: identical results for any split, and a dead worker replaced with its
members recomputed."""

import os
import signal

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
