"""A task's MuJoCo model as plain data for a 3-D view: every geom's kind, size, colour and pose in
its body's frame, and every body's world frame for rows of qpos (MuJoCo's own mj_kinematics).

The Rerun recorder draws the agent from this without importing MuJoCo (only envs/ does).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nsbench.envs.kinematics import Kinematics

GEOM_KINDS = {mujoco.mjtGeom.mjGEOM_PLANE: "plane", mujoco.mjtGeom.mjGEOM_SPHERE: "sphere",
              mujoco.mjtGeom.mjGEOM_CAPSULE: "capsule", mujoco.mjtGeom.mjGEOM_ELLIPSOID: "ellipsoid",
              mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder", mujoco.mjtGeom.mjGEOM_BOX: "box"}
VISIBLE_GROUPS = 3  # MuJoCo's viewer shows geom groups 0-2 by default


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """MuJoCo stores quaternions (w, x, y, z); Rerun takes (x, y, z, w)."""
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


@dataclass(frozen=True)
class Geom:
    name: str
    body: int           # index into Scene.bodies (0: the world)
    kind: str           # a value of GEOM_KINDS
    size: tuple         # MuJoCo's geom_size: radius / half-length / half-sizes, by kind
    pos: tuple          # position in the body's frame
    quat: tuple         # orientation in the body's frame, (x, y, z, w)
    rgba: tuple         # 0-255


class Scene:
    """model: a compiled MjModel; dt: seconds per control step (timestep x frame skip)."""

    def __init__(self, model, dt: float):
        self.model, self.dt = model, float(dt)
        self.kin = Kinematics(model)
        self.bodies = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in range(model.nbody)]
        self.geoms = [g for g in (self._geom(i) for i in range(model.ngeom)) if g is not None]

    def _geom(self, i: int) -> Geom | None:
        m = self.model
        kind = GEOM_KINDS.get(int(m.geom_type[i]))
        rgba = m.mat_rgba[m.geom_matid[i]] if m.geom_matid[i] >= 0 else m.geom_rgba[i]
        if kind is None or m.geom_group[i] >= VISIBLE_GROUPS or rgba[3] == 0:
            return None  # meshes, height fields and hidden geoms are not drawn
        return Geom(name=mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or f"geom{i}", body=int(m.geom_bodyid[i]),
                    kind=kind, size=tuple(m.geom_size[i]), pos=tuple(m.geom_pos[i]),
                    quat=tuple(wxyz_to_xyzw(m.geom_quat[i])), rgba=tuple(int(c) for c in np.round(rgba * 255)))

    @property
    def walls(self) -> list[Geom]:
        """Boxes fixed to the world (a maze's walls): drawn once, under every replay."""
        return [g for g in self.geoms if g.body == 0 and g.kind == "box"]

    def poses(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """((T, nbody, 3) world positions, (T, nbody, 4) orientations (x, y, z, w)) for rows of qpos."""
        xpos, xquat = self.kin.frames(qpos)
        return xpos, wxyz_to_xyzw(xquat)
