"""nsbench's deceptive maze as a gymnasium task (`NSBenchPointMaze-v0`, registered by
envs/tasks.py): a point mass in a U-shaped cup whose closed side faces the goal
(assets/point_maze.xml). The classic test of novelty search (Lehman & Stanley's maze; the
U-shaped trap of Conti et al., NeurIPS 2018): the reward leads straight into the cup's wall.

Observation: x, y, vx, vy. Reward per control step: minus the distance to the goal over 100,
and REACH_BONUS on the step that comes within GOAL_RADIUS of it, which ends the episode. So a
return above 0 means the goal was reached (an episode that never reaches it scores at most 0);
the sooner, the higher.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

MODEL = Path(__file__).with_name("assets") / "point_maze.xml"
GOAL = np.array([0.0, 5.0])
GOAL_RADIUS = 0.5
REACH_BONUS = 100.0
DISTANCE_SCALE = 0.01
FRAME_SKIP = 5       # 0.05 s per control step
RESET_NOISE = 0.1    # uniform, on position and velocity


def walls() -> list[tuple[str, float, float, float, float]]:
    """(name, centre x, centre y, half x, half y) of every wall, read from the MJCF (for figures:
    no MuJoCo needed)."""
    out = []
    for g in ET.parse(MODEL).getroot().iter("geom"):
        if g.get("class") == "wall":
            x, y, _ = (float(v) for v in g.get("pos").split())
            hx, hy, _ = (float(v) for v in g.get("size").split())
            out.append((g.get("name"), x, y, hx, hy))
    return out


def outcome(q: np.ndarray, xp=np) -> tuple[np.ndarray, np.ndarray]:
    """(reward, reached) for rows of qpos (x, y) after a control step (xp: numpy or jax.numpy)."""
    d = xp.sqrt(xp.sum(xp.square(q[:, :2] - GOAL), axis=1))
    reached = d < GOAL_RADIUS
    return -DISTANCE_SCALE * d + REACH_BONUS * reached, reached


class PointMazeEnv(MujocoEnv):
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 20}

    def __init__(self, **kwargs):
        obs = spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float64)
        super().__init__(str(MODEL), FRAME_SKIP, observation_space=obs, **kwargs)

    def _get_obs(self) -> np.ndarray:
        return np.concatenate([self.data.qpos, self.data.qvel]).astype(np.float64)

    def step(self, action):
        self.do_simulation(action, self.frame_skip)
        reward, reached = outcome(self.data.qpos[None, :])
        return self._get_obs(), float(reward[0]), bool(reached[0]), False, {}

    def reset_model(self):
        s = RESET_NOISE
        qpos = self.init_qpos + self.np_random.uniform(low=-s, high=s, size=self.model.nq)
        qvel = self.init_qvel + self.np_random.uniform(low=-s, high=s, size=self.model.nv)
        self.set_state(qpos, qvel)
        return self._get_obs()
