"""The checks a schema key names as its allowed values; each fails with one line:
`key=value: what is allowed`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass


class ConfigError(ValueError):
    """A bad config value; str() is the one line shown to the user."""


def fail(key: str, value, allowed: str):
    raise ConfigError(f"{key}={value!r}: {allowed}")


@dataclass(frozen=True)
class Int:
    lo: int | None = None
    hi: int | None = None
    allowed: str | None = None

    def __call__(self, key, v):
        if isinstance(v, bool) or not isinstance(v, int):
            fail(key, v, self.allowed or "must be an integer")
        if (self.lo is not None and v < self.lo) or (self.hi is not None and v > self.hi):
            rng = f">= {self.lo}" if self.hi is None else f"in [{self.lo}, {self.hi}]"
            fail(key, v, self.allowed or f"must be an integer {rng}")


@dataclass(frozen=True)
class Num:
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False

    def __call__(self, key, v):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            fail(key, v, "must be a number")
        if not math.isfinite(v):  # inf or nan would train on nothing and still end "complete"
            fail(key, v, "must be a finite number" + (f" in [{self.lo}, {self.hi}]" if self.hi is not None else
                                                     "" if self.lo is None else f" {'>' if self.lo_open else '>='} {self.lo}"))
        bad_lo = self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo)
        bad_hi = self.hi is not None and v > self.hi
        if bad_lo or bad_hi:
            left = "(" if self.lo_open else "["
            fail(key, v, f"must be in {left}{self.lo}, {self.hi}]" if self.hi is not None else
                 f"must be {'>' if self.lo_open else '>='} {self.lo}")


@dataclass(frozen=True)
class IsA:
    """A value of one type (bool is not taken for an int here: see Int)."""
    kind: type
    allowed: str

    def __call__(self, key, v):
        if not isinstance(v, self.kind):
            fail(key, v, self.allowed)


def Bool() -> IsA:  # noqa: N802 (reads like the other checks)
    return IsA(bool, "must be true or false")


def Text() -> IsA:  # noqa: N802
    return IsA(str, "must be a string")


def Table() -> IsA:  # noqa: N802
    """A free mapping (gymnasium kwargs, trace arguments): its keys are the task's business."""
    return IsA(Mapping, "must be a mapping, e.g. {} or {name: value}")


@dataclass(frozen=True)
class Choice:
    choices: tuple

    def __call__(self, key, v):
        if v not in self.choices:
            fail(key, v, f"allowed are {', '.join(map(str, self.choices))}")


@dataclass(frozen=True)
class Subset:
    """A comma-separated list (e.g. budget.sweeps: methods,sparsity), each item one of `choices`."""
    choices: tuple

    def __call__(self, key, v):
        items = [t.strip() for t in str(v).split(",")] if isinstance(v, str) else None
        if not items or not all(items) or any(t not in self.choices for t in items):
            fail(key, v, f"must be a comma-separated list of {', '.join(self.choices)}")


@dataclass(frozen=True)
class Layers:
    def __call__(self, key, v):
        if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or len(v) == 0 or not all(
                isinstance(h, int) and not isinstance(h, bool) and h >= 1 for h in v):
            fail(key, v if not isinstance(v, Sequence) or isinstance(v, str) else list(v),
                 "must be a non-empty list of positive integers, e.g. [100] or [100,50]")


@dataclass(frozen=True)
class Anything:
    def __call__(self, key, v):
        pass


@dataclass(frozen=True)
class Optional:
    check: object

    def __call__(self, key, v):
        if v is not None:
            self.check(key, v)


@dataclass(frozen=True)
class AutoOrInt:
    """`auto`, or an integer >= lo; `allowed` is the message for anything else."""
    lo: int
    allowed: str

    def __call__(self, key, v):
        if v != "auto":
            Int(self.lo, allowed=self.allowed)(key, v)


@dataclass(frozen=True)
class GymId:
    def __call__(self, key, v):
        import gymnasium as gym

        import nsbench.envs.tasks  # noqa: F401  registers nsbench's own tasks (the maze) by name only

        if v not in gym.registry:
            fail(key, v, "not a registered gymnasium id (e.g. Hopper-v5, HalfCheetah-v5)")
