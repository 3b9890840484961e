"""The agent in 3-D: a task's geoms as Rerun primitives, posed from a recorded episode's qpos
through MuJoCo's kinematics (envs/scene.py hands the poses over as plain arrays).

Every replayed episode (a recorded generation's centre, and its best member) is one row of a
line-up, side by side along y, under /bodies/<gen>_<who>: play the `episode_step` timeline and
the generations race each other; on the `generation` timeline the line-up grows as the run goes
and each row shows its episode's last pose. A row's bodies are logged as transforms over both
timelines (one send_columns call per body), its geoms once, in their body's frame.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

ROW_SPACING = 1.5   # metres (y) between recorded generations
BEST_OFFSET = 0.6   # metres (y) from a generation's centre to its best member
FLOOR_RGBA = (196, 206, 196, 255)


def rotate(quat_xyzw, v) -> np.ndarray:
    """v rotated by the unit quaternion (x, y, z, w)."""
    q = np.asarray(quat_xyzw, dtype=np.float64)
    u, w = q[:3], q[3]
    v = np.asarray(v, dtype=np.float64)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def primitive(geom, tint=None):
    """The Rerun archetype of one MuJoCo geom, placed by its pose in its body's frame."""
    rgba = np.array(geom.rgba, dtype=np.float64)
    if tint is not None:
        rgba[:3] = 0.45 * rgba[:3] + 0.55 * np.asarray(tint)
    colors, quat, pos, s = [rgba.astype(np.uint8)], [geom.quat], np.asarray(geom.pos), geom.size
    solid = rr.components.FillMode.Solid
    if geom.kind == "capsule":  # MuJoCo: centred, half-length s[1] along z; Rerun: from the origin along +z
        base = pos + rotate(geom.quat, [0.0, 0.0, -s[1]])
        return rr.Capsules3D(lengths=[2 * s[1]], radii=[s[0]], translations=[base], quaternions=quat,
                             colors=colors, fill_mode=solid)
    if geom.kind == "cylinder":
        return rr.Cylinders3D(lengths=[2 * s[1]], radii=[s[0]], centers=[pos], quaternions=quat, colors=colors,
                              fill_mode=solid)
    if geom.kind in ("sphere", "ellipsoid"):
        half = [s[0]] * 3 if geom.kind == "sphere" else s
        return rr.Ellipsoids3D(half_sizes=[half], centers=[pos], quaternions=quat, colors=colors, fill_mode=solid)
    return rr.Boxes3D(half_sizes=[s], centers=[pos], quaternions=quat, colors=colors, fill_mode=solid)


def rows_of(generations, spacing: float = ROW_SPACING) -> dict:
    """{(generation, who): y offset} for the line-up, who in ("centre", "best"); spacing 0: all
    in one place (a maze: the walls are where the episodes happened)."""
    out = {}
    for k, g in enumerate(generations):
        out[(g, "centre")] = -spacing * k
        out[(g, "best")] = (-spacing * k - BEST_OFFSET) if spacing else 0.0
    return out


class BodiesLogger:
    """Logs, for each replayed episode, a posed copy of the agent, and a floor (where the model
    has one) under the line-up so far: as long as the furthest run, as wide as the rows."""

    def __init__(self, rec, scene, generations, stride: int):
        self.rec, self.scene, self.stride = rec, scene, max(1, int(stride))
        # a model with walls is a maze: its world geoms (walls, goal) are drawn once and every
        # replay runs in the one maze; otherwise each row carries its own (a pendulum's rail)
        self.shared = [g for g in scene.geoms if g.body == 0 and g.kind != "plane"] if scene.walls else []
        self.rows = rows_of(sorted(generations), 0.0 if self.shared else ROW_SPACING)
        self.floors = [g for g in scene.geoms if g.kind == "plane"]
        self.x_range = [np.inf, -np.inf]

    def start(self) -> None:
        """Once the recording has its sinks."""
        self.rec.log("/bodies", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for geom in self.shared:
            self.rec.log(f"/bodies/walls/{geom.name}", primitive(geom), static=True)
        for geom in self.floors if self.shared else ():  # a maze's floor: as large as it is declared
            self._floor_box(geom, geom.pos[:2], geom.size[:2], static=True)

    def _floor_box(self, geom, centre, half, static=False) -> None:
        box = dataclasses.replace(geom, kind="box", size=(half[0], half[1], 0.005),
                                  pos=(centre[0], centre[1], geom.pos[2] - 0.005), rgba=FLOOR_RGBA)
        self.rec.log(f"/bodies/floor/{geom.name}", primitive(box), static=static)

    def _floor(self, xpos: np.ndarray, y: float) -> None:
        """MuJoCo's floors are planes of 40 m or more with a checker texture: drawn here as a flat
        box over the ground the episodes covered, in one plain colour."""
        self.x_range = [min(self.x_range[0], float(xpos[..., 0].min())), max(self.x_range[1], float(xpos[..., 0].max()))]
        (x0, x1), (y0, y1) = self.x_range, (min(0.0, y) - 1.0, max(0.0, y) + 1.0)
        for geom in self.floors:
            self._floor_box(geom, ((x0 + x1) / 2, (y0 + y1) / 2), ((x1 - x0) / 2 + 1.5, (y1 - y0) / 2))

    def eye(self) -> rrb.EyeControls3D:
        """A camera above and behind the line-up's start that follows the last replayed centre."""
        if self.shared:  # a maze: seen from above the start, slightly from the south
            return rrb.EyeControls3D(position=[0.0, -9.0, 14.0], look_target=[0.0, 1.5, 0.0])
        span = ROW_SPACING * len(self.rows) / 2
        last = max(g for g, _ in self.rows)
        return rrb.EyeControls3D(position=[-4.0, 4.0, 5.0], look_target=[1.0, -span / 2, 0.3],
                                 tracking_entity=f"/bodies/g{last:05d}_centre/{self.scene.bodies[1]}")

    def wanted(self, g: int) -> bool:
        return (g, "centre") in self.rows

    def log_episode(self, g: int, who: str, qpos: np.ndarray, steps: int, label: str = "") -> None:
        """qpos: (horizon + 1, nq) of one member; steps: the control steps its episode ran; label:
        text beside the row's start (none for the best member: it is drawn tinted blue)."""
        path = f"/bodies/g{g:05d}_{who}"
        at = np.unique(np.append(np.arange(0, steps + 1, self.stride), steps))
        xpos, xquat = self.scene.poses(qpos[at])
        self.rec.set_time("generation", sequence=g)
        self.rec.set_time("episode_step", sequence=0)
        if not self.shared:
            self._floor(xpos[:, 1:], self.rows[(g, who)])
        self.rec.log(path, rr.Transform3D(translation=[0.0, self.rows[(g, who)], 0.0]))
        if label:
            self.rec.log(f"{path}/label", rr.Points3D([[xpos[0, 1, 0] - 1.2, 0.0, 0.05]], labels=[label],
                                                       radii=rr.Radius.ui_points(0.1), show_labels=True))
        tint = (90, 140, 255) if who == "best" else None
        for geom in self.scene.geoms:
            if geom.kind != "plane" and geom not in self.shared:
                self.rec.log(f"{path}/{self.scene.bodies[geom.body]}/{geom.name}", primitive(geom, tint))
        self.rec.disable_timeline("episode_step")
        times = [rr.TimeColumn("episode_step", sequence=at), rr.TimeColumn("generation", sequence=np.full(len(at), g))]
        for b in range(1, len(self.scene.bodies)):  # the world body (0) stays where the row is
            self.rec.send_columns(f"{path}/{self.scene.bodies[b]}", indexes=times,
                                  columns=rr.Transform3D.columns(translation=xpos[:, b].astype(np.float32),
                                                                 quaternion=xquat[:, b].astype(np.float32)))
