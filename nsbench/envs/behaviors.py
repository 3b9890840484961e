"""Behaviour characteristics (BCs) and display traces, computed from a batch of joint positions.

A BC function maps (qpos (m, nq), start) -> (m, d); the evaluator samples it at L equally
spaced times over the episode and flattens the result. `start` is what the function's `start`
hook returned from qpos right after reset, so BCs can be relative to the start. Working on
plain qpos arrays lets every backend share these functions. A new task needs at most one new
function registered here.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

BC_FUNCTIONS: dict[str, "BehaviorFn"] = {}
TRACE_FUNCTIONS: dict[str, Callable] = {}


class BehaviorFn:
    def __init__(self, fn: Callable, dim: Callable[[int], int], start: Callable | None = None):
        self.fn, self.dim = fn, dim
        self.start = start or (lambda qpos: None)


def register_bc(name: str, dim: Callable[[int], int], start: Callable | None = None):
    """dim: nq -> BC dimension per sample."""
    def deco(fn):
        BC_FUNCTIONS[name] = BehaviorFn(fn, dim, start)
        return fn
    return deco


def register_trace(name: str):
    def deco(fn):
        TRACE_FUNCTIONS[name] = fn
        return fn
    return deco


# --- behaviour characteristics -------------------------------------------------------------

@register_bc("joint_positions", dim=lambda nq: nq)
def joint_positions(qpos, start):
    """Pendulums: cart position and pole hinge angles, the paper's 'cart and pole positions'."""
    return qpos.copy()


@register_bc("forward_offset_xz", dim=lambda nq: 2, start=lambda qpos: qpos[:, :2].copy())
def forward_offset_xz(qpos, start):
    """Planar locomotion: torso (x, z) relative to its position after reset, x clipped at 0 so
    running backwards is not novel. qpos[0:2] are the rootx/rootz slide joints of the gymnasium
    Hopper and HalfCheetah models."""
    off = qpos[:, :2] - start
    off[:, 0] = np.maximum(off[:, 0], 0.0)
    return off


# --- display traces (2-D points for the Rerun view; never used for novelty) ------------------

@register_trace("root_xz")
def root_xz(qpos):
    """Torso x-z in world coordinates: shows hops, falls and backward runs."""
    return qpos[:, :2].copy()


@register_trace("pole_tip_xz")
def pole_tip_xz(qpos, pole_lengths=(0.6,)):
    """Tip of the last pole in world x-z, from the cart position qpos[0] and the hinge angles
    qpos[1:] of a chain of poles of the given lengths (0.6 m each in the gymnasium models)."""
    angles = np.cumsum(qpos[:, 1 : 1 + len(pole_lengths)], axis=1)
    lengths = np.asarray(pole_lengths)
    x = qpos[:, 0] + (lengths * np.sin(angles)).sum(axis=1)
    z = (lengths * np.cos(angles)).sum(axis=1)
    return np.stack([x, z], axis=1)


def sample_steps(horizon: int, length: int) -> np.ndarray:
    """The 1-based step counts at which the L samples are taken: equally spaced over the full
    horizon, the last one at the horizon. An episode that ends at step T < horizon holds its
    last position for every later sample, so a fall early on reads as 'standing still after
    the fall' and every BC has exactly L points."""
    if length < 2 or length > horizon:
        raise ValueError(f"behavior.length={length}: must be in [2, {horizon}] (the episode length)")
    return np.rint(np.arange(1, length + 1) * horizon / length).astype(int)
