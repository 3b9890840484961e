"""Body positions for rows of qpos, through MuJoCo's own forward kinematics (mj_kinematics):
what a BC needs beyond the joint positions (centres of mass, body origins), and the body frames
a 3-D view poses the agent with."""

from __future__ import annotations

import mujoco
import numpy as np


class Kinematics:
    def __init__(self, model):
        self.model = model
        self.data = mujoco.MjData(model)
        self.mass = model.body_mass.copy()

    def _poses(self, qpos: np.ndarray, field: str, bodies=None) -> np.ndarray:
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, b) for b in bodies] if bodies else None
        out = []
        for row in np.atleast_2d(qpos):
            self.data.qpos[:] = row
            mujoco.mj_kinematics(self.model, self.data)
            pos = getattr(self.data, field)
            out.append((pos[ids] if ids is not None else pos).copy())
        return np.stack(out)

    def body_origins(self, qpos: np.ndarray, bodies) -> np.ndarray:
        """(m, len(bodies), 3) world positions of the named bodies' frames (MuJoCo's xpos)."""
        return self._poses(qpos, "xpos", bodies)

    def centre_of_mass(self, qpos: np.ndarray) -> np.ndarray:
        """(m, 3) mass-weighted mean of the bodies' centres of mass (xipos), the world included."""
        xipos = self._poses(qpos, "xipos")
        return (self.mass[None, :, None] * xipos).sum(axis=1) / self.mass.sum()

    def frames(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """((m, nbody, 3) xpos, (m, nbody, 4) xquat as MuJoCo's w, x, y, z): every body's frame."""
        rows = np.atleast_2d(qpos)
        xpos, xquat = np.empty((len(rows), self.model.nbody, 3)), np.empty((len(rows), self.model.nbody, 4))
        for i, row in enumerate(rows):
            self.data.qpos[:] = row
            mujoco.mj_kinematics(self.model, self.data)
            xpos[i], xquat[i] = self.data.xpos, self.data.xquat
        return xpos, xquat
