"""Adaptive reward pressure w (Sec. III-D of the paper, after Conti et al. 2018, NSRA-ES)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class RewardPressure:
    """w starts at `initial`. A new best centre return raises w by `delta` and resets the
    stagnation counter; `patience` stagnant generations in a row lower w by `delta`."""

    initial: float = 1.0
    adapt: bool = False
    delta: float = 0.05
    patience: int = 50
    w: float = field(init=False)
    best: float = field(init=False, default=float("-inf"))
    stagnation: int = field(init=False, default=0)

    def __post_init__(self):
        self.w = float(self.initial)

    def update(self, centre_return: float) -> float:
        """Feed this generation's centre return; returns the w for the next generation."""
        if centre_return > self.best:
            self.best = float(centre_return)
            self.stagnation = 0
            if self.adapt:
                self.w = min(1.0, self.w + self.delta)
        else:
            self.stagnation += 1
            if self.stagnation >= self.patience:
                if self.adapt:
                    self.w = max(0.0, self.w - self.delta)
                self.stagnation = 0
        return self.w

    def state_dict(self) -> dict:
        return {"w": self.w, "best": self.best, "stagnation": self.stagnation}

    def load_state_dict(self, state: dict) -> None:
        self.w, self.best, self.stagnation = float(state["w"]), float(state["best"]), int(state["stagnation"])
