"""The progress line: generation, returns, novelty, w and speed, every N generations."""

from __future__ import annotations

import logging
import time

log = logging.getLogger("nsbench")


class ProgressLine:
    def __init__(self, generations: int, every: int = 10, label: str = ""):
        self.generations, self.every, self.label = generations, max(1, every), label
        self.t0 = time.perf_counter()
        self.steps0 = None

    def on_generation(self, record) -> None:
        m = record.metrics
        g = m["generation"] + 1
        if g % self.every and g != self.generations:
            return
        elapsed = time.perf_counter() - self.t0
        nov = "" if m["novelty_mean"] != m["novelty_mean"] else f" | novelty {m['novelty_mean']:.3g}"
        log.info(f"{self.label}gen {g:>5}/{self.generations} | centre {m['centre_return']:9.1f} | "
                 f"pop mean {m['pop_return_mean']:8.1f} max {m['pop_return_max']:8.1f}{nov} | w {m['w']:.2f} | "
                 f"{m['env_steps'] / max(elapsed, 1e-9):,.0f} steps/s")
