"""Power from a pilot, before a study's runs: per row of a protocol's claims, how many paired seeds
make the verdict the row could reach come out right, by simulating analysis/judged.py's rules (the
exact sign-flip test shifted by delta, each direction at alpha / 2, Holm within the claim's family)
on normal per-seed differences with the pilot's spread; and, for a two-look plan, the per-look
threshold that keeps each direction's family-wise error at alpha / 2, found and checked the same way.

"Power at delta": a verdict needs the difference beyond a bound delta away from 0, so a true
difference of exactly delta is decided no more often than alpha. The power asked for is that of a
truth delta beyond the bound: a true difference of 2 delta read as *holds*, and a true difference of
0 read as *negligible* (both one-sided tests of the latter must pass); a row's power is the smaller.
The spread is the pilot's, measured on its own final-performance definition (one episode per
generation, a trailing mean): a study that scores the final centre on K evaluation episodes has
less noise per seed, so these n are on the safe side.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from nsbench.analysis import judged, stats

FLIPS = 4096      # sign flips per simulated test: all 2^n up to 12 seeds, one fixed sample beyond
SIMS = 1000       # simulated studies per (n, scenario)
SEED = 0          # fixed: the same table on every run
VERDICTS = ("holds", "fails", "negligible", "inconclusive")


@dataclasses.dataclass(frozen=True)
class Row:
    """One comparison of a claim's family, with the spread a pilot measured for it."""
    claim: str
    task: str
    a: str
    b: str
    delta: float
    sd: float          # of the per-seed difference a - b in the pilot
    pilot: str         # which pilot, how many seeds, at how many generations
    mean: float        # the pilot's mean difference (shown, not used: the power is at delta)


def _signs(n: int, rng) -> tuple[np.ndarray, bool]:
    if 2**n <= FLIPS:
        return stats._signs(n).astype(np.float64), True
    return rng.choice([-1.0, 1.0], size=(FLIPS, n)), False


def p_greater(d: np.ndarray, signs: np.ndarray, exact: bool) -> np.ndarray:
    """The sign-flip test's one-sided p of mean > 0 for each row of d (simulations x seeds), as
    stats.sign_flip_p computes it (a fixed sample of flips past 12 seeds here, for speed)."""
    observed = d.sum(axis=1, keepdims=True)
    hits = np.count_nonzero(d @ signs.T >= observed - stats.tolerance(observed), axis=1)
    return hits / signs.shape[0] if exact else (hits + 1) / (signs.shape[0] + 1)


def holm(p: np.ndarray) -> np.ndarray:
    """verdicts.holm along the last axis (a family per row of p)."""
    m = p.shape[-1]
    order = np.argsort(p, axis=-1, kind="stable")
    ranked = np.take_along_axis(p, order, axis=-1) * (m - np.arange(m))
    adjusted = np.minimum(1.0, np.maximum.accumulate(ranked, axis=-1))
    out = np.empty_like(adjusted)
    np.put_along_axis(out, order, adjusted, axis=-1)
    return out


def verdicts(d: np.ndarray, deltas: np.ndarray, threshold: float, signs, exact) -> np.ndarray:
    """Each simulated family's verdicts (simulations x rows, indices into VERDICTS) from per-seed
    differences d (simulations x rows x seeds), as judged.family gives them."""
    def p(x):  # (sims, rows, n) -> (sims, rows)
        s, r, n = x.shape
        return p_greater(x.reshape(s * r, n), signs, exact).reshape(s, r)

    shift = deltas[None, :, None]
    better, worse = holm(p(d - shift)), holm(p(-(d + shift)))
    within = holm(np.maximum(p(d + shift), p(-(d - shift))))
    return np.select([better < threshold, worse < threshold, within < threshold], [0, 1, 2], default=3)


def _draw(rows: list[Row], truth: str, n: int, sims: int, rng) -> np.ndarray:
    """Per-seed differences of a family: every row's true difference 2 delta ("better") or 0 ("equal")."""
    mean = np.array([2 * r.delta if truth == "better" else 0.0 for r in rows])
    sd = np.array([max(r.sd, 1e-9 * r.delta) for r in rows])
    return mean[None, :, None] + sd[None, :, None] * rng.standard_normal((sims, len(rows), n))


def power(rows: list[Row], looks: tuple, threshold: float, alpha: float, sims: int = SIMS) -> np.ndarray:
    """Each row's power (the smaller of P(holds | 2 delta) and P(negligible | 0)) when its family is
    judged at the last of `looks` seeds, or at the first look that decides it with a per-look `threshold`
    (one look: threshold alpha / 2)."""
    rng = np.random.default_rng(SEED)
    out = []
    for truth, right in (("better", 0), ("equal", 2)):
        d = _draw(rows, truth, looks[-1], sims, rng)
        decided = np.full((sims, len(rows)), 3)
        for n in looks:
            signs, exact = _signs(n, rng)
            v = verdicts(d[:, :, :n], np.array([r.delta for r in rows]), threshold, signs, exact)
            decided = np.where(decided == 3, v, decided)
        out.append((decided == right).mean(axis=0))
    return np.minimum(*out)


def families(rows: list[Row]) -> dict:
    """The rows with a pilot spread, by claim: Holm adjusts within each claim's family."""
    out = {}
    for r in rows:
        if np.isfinite(r.sd):
            out.setdefault(r.claim, []).append(r)
    return out


def seeds_for(rows: list[Row], target: float, alpha: float, most: int, sims: int = SIMS) -> dict:
    """Per row (by identity), the fewest seeds up to `most` at which its power reaches `target` in one
    look, its family judged with it (None: not within `most`)."""
    need = {}
    for family in families(rows).values():
        left = list(family)
        for n in range(stats.MIN_SEEDS, most + 1):
            reached = power(family, (n,), alpha / 2, alpha, sims) >= target
            for r, ok in zip(family, reached):
                if ok and r in left:
                    need[id(r)] = n
                    left.remove(r)
            if not left:
                break
    return need


def plan_power(rows: list[Row], looks: tuple, threshold: float, alpha: float, sims: int = SIMS) -> dict:
    """Per row (by identity), its power under a plan (looks, per-look threshold), family by family."""
    out = {}
    for family in families(rows).values():
        out.update(zip([id(r) for r in family], power(family, looks, threshold, alpha, sims)))
    return out


def false_rate(looks: tuple, threshold: float, m: int, sims: int) -> float:
    """P(at least one false *holds* in a family of m rows, each at the bound of its null: a true
    difference of exactly delta), over the looks: the family-wise error of one direction."""
    rng = np.random.default_rng(SEED + 1)
    d = rng.standard_normal((sims, m, looks[-1]))  # d - delta, scale-free (the test is)
    wrong = np.zeros(sims, dtype=bool)
    for n in looks:
        signs, exact = _signs(n, rng)
        s = d[:, :, :n]
        p = holm(p_greater(s.reshape(sims * m, n), signs, exact).reshape(sims, m))
        wrong |= (p < threshold).any(axis=1)
    return float(wrong.mean())


def pocock_threshold(looks: tuple, alpha: float, sims: int = 20_000) -> float:
    """The largest per-look threshold (the same at every look) whose error over the looks, for one
    row at the bound of its null, is at most alpha / 2: Pocock's rule, found by simulating the
    exact test itself (its p-values are discrete: the threshold is one of them)."""
    rng = np.random.default_rng(SEED + 2)
    d = rng.standard_normal((sims, looks[-1]))
    ps = []
    for n in looks:
        signs, exact = _signs(n, rng)
        ps.append(p_greater(d[:, :n], signs, exact))
    first = np.min(ps, axis=0)  # a row is (falsely) decided when any look's p is below the threshold
    candidates = np.unique(np.concatenate(ps))
    ok = [c for c in candidates if (first < c).mean() <= alpha / 2]
    return float(max(ok)) if ok else 0.0


def pilot_rows(protocol, pilots: dict) -> list[Row]:
    """Every row of the protocol's claims with its spread from the pilot of the most generations
    that ran both arms on its task (pilots: name -> one-row-per-generation frame of methods runs)."""
    finals = {}
    for name, metrics in pilots.items():
        if len(metrics):
            runs = judged.per_run(metrics, "paper")
            finals[name] = (int(metrics["generations"].max()), runs)
    rows = []
    for claim in protocol.claims:
        for c in protocol.family(claim):
            best = None
            for name, (gens, runs) in finals.items():
                t = runs[runs["env.name"] == c.task].pivot_table(index="seed", columns="method.name", values="final")
                if c.a in t and c.b in t:
                    d = (t[c.a] - t[c.b]).dropna()
                    if len(d) >= 2 and (best is None or gens > best[0]):
                        best = (gens, name, d)
            if best is None:
                rows.append(Row(claim, c.task, c.a, c.b, protocol.delta(c.task), np.nan, "no pilot", np.nan))
                continue
            gens, name, d = best
            rows.append(Row(claim, c.task, c.a, c.b, protocol.delta(c.task), float(d.std(ddof=1)),
                            f"{name}: {len(d)} seeds at {gens} generations", float(d.mean())))
    return rows


def table(rows: list[Row], need: dict, looks: tuple, threshold: float, alpha: float) -> pd.DataFrame:
    """The printed table: per row its delta, the pilot's spread, the seeds one look needs, and its
    power under the plan (looks, per-look threshold)."""
    at_plan = plan_power(rows, looks, threshold, alpha)
    return pd.DataFrame([{"claim": r.claim, "comparison": f"{r.task}: {r.a} - {r.b}", "delta": r.delta,
                          "pilot sd": r.sd, "sd/delta": r.sd / r.delta, "pilot mean": r.mean, "pilot": r.pilot,
                          "seeds for 80%": need.get(id(r)), f"power at {'+'.join(map(str, looks))}":
                          at_plan.get(id(r), np.nan)} for r in rows])
