"""Behaviour characteristics (BCs) and display traces, computed from a batch of joint positions.

A BC function maps (qpos (m, nq), start) -> (m, d); the evaluator samples it at L times over
the episode and flattens the result. `start` is what the function's `start` hook returned from
qpos right after reset, so BCs can be relative to the start. Working on plain qpos arrays lets
every backend share these functions. A BC registered with kinematic=True also gets `kin` (body
positions from MuJoCo's kinematics, envs/kinematics.py). A new task needs at most one new
function registered here.

The authors' BCs (rajcscw/novelty-guided-rl at 612a1c7, environments/behaviors.py) are here
too, as the `authors` counterpart of each paper BC (AUTHORS_BC), with their sampling of the L
points (episode_sample_steps).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

BC_FUNCTIONS: dict[str, "BehaviorFn"] = {}
TRACE_FUNCTIONS: dict[str, Callable] = {}


AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


class BehaviorFn:
    def __init__(self, fn: Callable, dim: Callable, start: Callable | None = None, kinematic: bool = False,
                 labels: Callable | None = None, slides: str | None = None):
        self.fn, self.dim, self.kinematic = fn, dim, kinematic
        self._labels = labels
        self._start = start or (lambda qpos, *kin: None)
        self.slides = slides  # e.g. "xz": qpos[0:2] are slide joints along x and z

    def problem(self, model) -> str | None:
        """Why this BC does not fit the model (None where it does): a BC that reads qpos[0:k] as
        slide joints along given axes checks that the model's first joints are just those."""
        if not self.slides:
            return None
        import mujoco

        want = ", ".join(f"qpos[{i}] a slide along {a}" for i, a in enumerate(self.slides))
        have = []
        for j in range(min(model.njnt, len(self.slides))):
            kind = mujoco.mjtJoint(int(model.jnt_type[j])).name.removeprefix("mjJNT_").lower()
            axis = next((a for a, v in AXES.items() if np.allclose(model.jnt_axis[j], v)),
                        "(" + ", ".join(f"{c:g}" for c in model.jnt_axis[j]) + ")")
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint {j}"
            have.append((int(model.jnt_qposadr[j]), kind, axis, name))
        fits = len(have) == len(self.slides) and all(
            adr == i and kind == "slide" and axis == a for i, ((adr, kind, axis, _), a) in enumerate(zip(have, self.slides)))
        if fits:
            return None
        found = ", ".join(f"qpos[{adr}] {name}: a {kind}" + (f" along {axis}" if kind in ("slide", "hinge") else "")
                          for adr, kind, axis, name in have) or "no joints"
        return f"reads {want}; this model has {found}"

    def start(self, qpos, kin=None):
        return self._start(qpos, kin) if self.kinematic else self._start(qpos)

    def at(self, qpos, start, kin=None):
        return self.fn(qpos, start, kin) if self.kinematic else self.fn(qpos, start)

    def labels(self, model) -> list[str]:
        """What each BC dimension is, for plots (one label per dimension)."""
        d = self.dim(model)
        named = list(self._labels(model)) if self._labels else []
        return (named + [f"BC dim {i}" for i in range(len(named), d)])[:d]


def register_bc(name: str, dim: Callable, start: Callable | None = None, kinematic: bool = False,
                labels: Callable | None = None, slides: str | None = None):
    """dim: the MuJoCo model -> BC dimension per sample; labels: the model -> what each dimension
    is; slides: the axes of the slide joints it reads as qpos[0:k] (checked against each task's model)."""
    def deco(fn):
        BC_FUNCTIONS[name] = BehaviorFn(fn, dim, start, kinematic, labels, slides)
        return fn
    return deco


TRACE_LABELS: dict[str, tuple] = {}


def register_trace(name: str, labels: tuple = ("x", "z")):
    """labels: what the trace's two coordinates are, for plots."""
    def deco(fn):
        TRACE_FUNCTIONS[name] = fn
        TRACE_LABELS[name] = labels
        return fn
    return deco


def _joint_labels(model) -> list[str]:
    import mujoco

    names = []
    for j in range(model.njnt):  # pendulums: one slide (the cart) and hinges, one qpos each
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint {j}"
        slide = model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE
        names.append(f"{name} position (m)" if slide else f"{name} angle (rad)")
    return names


# --- behaviour characteristics -------------------------------------------------------------

@register_bc("joint_positions", dim=lambda model: model.nq, labels=_joint_labels)
def joint_positions(qpos, start):
    """Pendulums: cart position and pole hinge angles, the paper's 'cart and pole positions'."""
    return qpos.copy()


@register_bc("forward_offset_xz", dim=lambda model: 2, start=lambda qpos: qpos[:, :2].copy(),
             labels=lambda model: ("forward progress (m)", "height change (m)"), slides="xz")
def forward_offset_xz(qpos, start):
    """Planar locomotion: torso (x, z) relative to its position after reset, x clipped at 0 so
    running backwards is not novel. qpos[0:2] are the rootx/rootz slide joints of the gymnasium
    Hopper and HalfCheetah models."""
    off = qpos[:, :2] - start
    off[:, 0] = np.maximum(off[:, 0], 0.0)
    return off


@register_bc("position_xy", dim=lambda model: 2, labels=lambda model: ("x (m)", "y (m)"), slides="xy")
def position_xy(qpos, start):
    """The maze: where the point mass is (qpos[0:2], its x and y slide joints), in the maze's
    own coordinates, so a BC's last point is where the episode ended."""
    return qpos[:, :2].copy()


# --- the authors' BCs (their counterparts of the two above) ---------------------------------

AUTHORS_BC = {"forward_offset_xz": "authors_com_offset_sq", "joint_positions": "authors_body_origins_xy",
              "position_xy": "position_xy"}  # the maze is not theirs: its BC is the same under both
PENDULUM_BODIES = ("cart", "pole", "pole2")


@register_bc("authors_com_offset_sq", dim=lambda model: 2, kinematic=True,
             start=lambda qpos, kin: kin.centre_of_mass(qpos)[:, :2],
             labels=lambda model: ("(centre of mass dx)^2 (m^2)", "(centre of mass dy)^2 (m^2)"))
def authors_com_offset_sq(qpos, start, kin):
    """The authors' locomotion BC: the squared offset of the mass-weighted centre of mass (x, y)
    from its position after reset, x clipped at the start first (get_behavoir_characteristic,
    _get_pos). In the planar tasks y never moves, so it is 1-D squared forward progress."""
    com = kin.centre_of_mass(qpos)[:, :2]
    com[:, 0] = np.maximum(com[:, 0], start[:, 0])
    return (com - start) ** 2


def _pendulum_bodies(model):
    import mujoco

    return [b for b in PENDULUM_BODIES if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) != -1]  # -1: absent


@register_bc("authors_body_origins_xy", dim=lambda model: 2 * len(_pendulum_bodies(model)), kinematic=True,
             labels=lambda model: [f"{b} origin {c} (m)" for b in _pendulum_bodies(model) for c in "xy"])
def authors_body_origins_xy(qpos, start, kin):
    """The authors' pendulum BC: (x, y) of the cart's and each pole's body origin
    (get_body_com). A pole's origin is its hinge, so InvertedPendulum's BC is the cart's x (and
    constants); InvertedDoublePendulum's adds the x of the first pole's tip."""
    return kin.body_origins(qpos, _pendulum_bodies(kin.model))[:, :, :2].reshape(len(qpos), -1)


# --- display traces (2-D points for the Rerun view; never used for novelty) ------------------

@register_trace("root_xz", labels=("torso x (m)", "torso height z (m)"))
def root_xz(qpos):
    """Torso x-z in world coordinates: shows hops, falls and backward runs."""
    return qpos[:, :2].copy()


@register_trace("root_xy", labels=("x (m)", "y (m)"))
def root_xy(qpos):
    """A planar point mass: its x-y position (the maze seen from above)."""
    return qpos[:, :2].copy()


@register_trace("pole_tip_xz", labels=("pole tip x (m)", "pole tip height (m)"))
def pole_tip_xz(qpos, pole_lengths=(0.6,)):
    """Tip of the last pole in world x-z, from the cart position qpos[0] and the hinge angles
    qpos[1:] of a chain of poles of the given lengths (0.6 m each in the gymnasium models)."""
    angles = np.cumsum(qpos[:, 1 : 1 + len(pole_lengths)], axis=1)
    lengths = np.asarray(pole_lengths)
    x = qpos[:, 0] + (lengths * np.sin(angles)).sum(axis=1)
    z = (lengths * np.cos(angles)).sum(axis=1)
    return np.stack([x, z], axis=1)


def episode_sample_steps(steps: int, length: int) -> np.ndarray:
    """The authors' L points of an episode that ran `steps` control steps (utility.py,
    get_equi_spaced_points, over objective.py's trajectory): their trajectory holds the states
    after steps 1..T-1 (not the last, terminal one); they take every ceil((T-1)/L)-th of those
    from the first, the last one left out, and pad at the front with the first. Returns 1-based
    step counts; 0 where the trajectory was empty (T = 1: their code made a BC of zeros)."""
    n = steps - 1
    if n <= 0:
        return np.zeros(length, dtype=int)
    idx = np.arange(0, n - 1, int(np.ceil(n / length)))
    idx = np.concatenate([np.zeros(length - len(idx), dtype=int), idx])
    return idx + 1


def sample_steps(horizon: int, length: int) -> np.ndarray:
    """The 1-based step counts at which the L samples are taken: equally spaced over the full
    horizon, the last one at the horizon. An episode that ends at step T < horizon holds its
    last position for every later sample, so a fall early on reads as 'standing still after
    the fall' and every BC has exactly L points."""
    if length < 2 or length > horizon:
        raise ValueError(f"behavior.length={length}: must be in [2, {horizon}] (the episode length)")
    return np.rint(np.arange(1, length + 1) * horizon / length).astype(int)
