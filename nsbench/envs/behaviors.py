"""Behaviour characteristics (BCs) and display traces, read from a MuJoCo env's state.

A BC function maps (env, start) -> a small position vector; the evaluator samples it at L
equally spaced times over the episode and flattens the result. `start` is what the same
function's `start` hook returned right after reset (e.g. the torso's initial position), so BCs
can be relative to the start. A new task needs at most one new function registered here.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

BC_FUNCTIONS: dict[str, "BehaviorFn"] = {}
TRACE_FUNCTIONS: dict[str, Callable] = {}


class BehaviorFn:
    def __init__(self, fn: Callable, dim: Callable[[object], int], start: Callable | None = None):
        self.fn, self.dim, self.start = fn, dim, start or (lambda env: None)


def register_bc(name: str, dim: Callable[[object], int], start: Callable | None = None):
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

@register_bc("joint_positions", dim=lambda env: env.unwrapped.model.nq)
def joint_positions(env, start):
    """Pendulums: cart position and pole hinge angles (qpos), as the paper's 'cart and pole
    positions'."""
    return env.unwrapped.data.qpos.copy()


@register_bc("forward_offset_xz", dim=lambda env: 2,
             start=lambda env: env.unwrapped.data.qpos[:2].copy())
def forward_offset_xz(env, start):
    """Planar locomotion: torso (x, z) relative to its position after reset, x clipped at 0 so
    running backwards is not novel. qpos[0:2] are the rootx/rootz slide joints in the gymnasium
    Hopper and HalfCheetah models."""
    off = env.unwrapped.data.qpos[:2] - start
    off[0] = max(off[0], 0.0)
    return off


# --- display traces (2-D points for the Rerun view; never used for novelty) ------------------

@register_trace("root_xz")
def root_xz(env):
    """Torso x-z in world coordinates: shows hops, falls and backward runs."""
    return env.unwrapped.data.qpos[:2].copy()


@register_trace("pole_tip_xz")
def pole_tip_xz(env):
    """Tip of the last pole in world x-z: the site 'tip' if the model has one, else the far end
    of the last geom (2 * geom centre - body origin, for a capsule starting at its body)."""
    u = env.unwrapped
    if u.model.nsite:
        p = u.data.site_xpos[-1]
    else:
        g = u.model.ngeom - 1
        p = 2.0 * u.data.geom_xpos[g] - u.data.xpos[u.model.geom_bodyid[g]]
    return np.array([p[0], p[2]])


def sample_steps(horizon: int, length: int) -> np.ndarray:
    """The 1-based step counts at which the L samples are taken: equally spaced over the full
    horizon, the last one at the horizon. An episode that ends at step T < horizon holds its
    last position for every later sample, so a fall early on reads as 'standing still after
    the fall' and every BC has exactly L points."""
    if length < 2 or length > horizon:
        raise ValueError(f"behavior.length={length}: must be in [2, {horizon}] (the episode length)")
    return np.rint(np.arange(1, length + 1) * horizon / length).astype(int)
