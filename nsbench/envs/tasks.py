"""Task specifications: a gymnasium id plus how to read its behaviour. Data, not code."""

from __future__ import annotations

import contextlib
import sys
from dataclasses import dataclass, field

import gymnasium as gym

from nsbench.envs.behaviors import BC_FUNCTIONS, TRACE_FUNCTIONS

# The project's own task (a string entry point: registering imports neither MuJoCo nor the module)
if "NSBenchPointMaze-v0" not in gym.registry:
    gym.register("NSBenchPointMaze-v0", entry_point="nsbench.envs.point_maze:PointMazeEnv")


# gymnasium's half_cheetah.xml sets a compiler attribute MuJoCo 4 deprecates; MuJoCo prints that from C
# (mju_warning, not a Python warning), once per process. Only that message is dropped while a model loads.
@contextlib.contextmanager
def _without_settotalmass_warning():
    import mujoco

    previous = mujoco.get_mju_user_warning()

    def warn(msg):  # any other message as MuJoCo's own handler shows it: the log file, then stderr
        if msg.startswith("compiler attribute 'settotalmass' is deprecated"):
            return
        if previous:
            return previous(msg)
        mujoco.mju_writeLog("WARNING", msg)
        print(f"WARNING: {msg}\n", file=sys.stderr)

    mujoco.set_mju_user_warning(warn)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)


@dataclass(frozen=True)
class TaskSpec:
    name: str
    gym_id: str
    max_episode_steps: int
    bc: str
    trace: str | None = None
    trace_args: dict = field(default_factory=dict)
    kwargs: dict = field(default_factory=dict)

    def make(self):
        """The bare env: no TimeLimit (the evaluator owns the horizon), no env checker."""
        try:
            with _without_settotalmass_warning():
                env = gym.make(self.gym_id, disable_env_checker=True, **self.kwargs)
        except gym.error.Error as exc:  # unknown id, missing extra, bad kwargs
            raise ValueError(f"env.gym_id={self.gym_id!r}: gymnasium cannot make it ({exc})") from exc
        return env.unwrapped

    def validate(self) -> None:
        if self.bc not in BC_FUNCTIONS:
            raise ValueError(f"env.bc={self.bc!r}: allowed are {', '.join(sorted(BC_FUNCTIONS))}")
        if self.trace is not None and self.trace not in TRACE_FUNCTIONS:
            raise ValueError(f"env.trace={self.trace!r}: allowed are {', '.join(sorted(TRACE_FUNCTIONS))}")
        if self.gym_id not in gym.registry:
            raise ValueError(f"env.gym_id={self.gym_id!r}: not a registered gymnasium id "
                             "(e.g. Hopper-v5, HalfCheetah-v5, InvertedPendulum-v5)")
