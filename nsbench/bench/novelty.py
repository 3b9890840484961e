"""Novelty cost (claim 6 of the paper): kNN and AE scoring time per archive size, and the
sequence AE's (novelty=seq_ae, the paper's conjecture) beside them."""

from __future__ import annotations

import functools
import statistics

import numpy as np

from nsbench.bench.timing import median_time


def bench_novelty(sizes=(10**3, 10**4, 10**5, 10**6), dim=100, queries=50, repeats=5, points=50):
    """Scoring cost per archive/buffer size. All scorers are built first and timed round-robin,
    so drift on a shared machine spreads over every size instead of biasing one. The sequence
    AE reads the dim values as `points` points (Hopper's BC: 50 points of x, z)."""
    from nsbench.envs.behaviors import sample_steps
    from nsbench.novelty import AENovelty, KNNNovelty, SeqAENovelty

    rng = np.random.default_rng(0)
    q = rng.normal(size=(queries, dim))
    scorers = []
    for n in sizes:
        data = rng.normal(size=(n, dim))
        knn = KNNNovelty(dim, k=10, archive_size=n)
        knn.add(data)
        ae = AENovelty(dim, hidden=(100,), sparsity=0.25, archive_size=n, seed=0)
        ae.add(data)
        seq = SeqAENovelty(dim, sample_steps(1000, points), archive_size=n, seed=0)
        seq.add(data)
        del data
        knn.score(q)  # warm-up: first calls pay allocation, dispatch and cache misses
        for _ in range(50):
            ae.score(q)
        for _ in range(5):
            seq.score(q)
        ae.update(), seq.update()
        scorers.append((n, knn, ae, seq))
    times = {n: {"knn": [], "ae": [], "upd": [], "seq": [], "seq_upd": []} for n in sizes}
    for _ in range(repeats):
        for n, knn, ae, seq in scorers:
            times[n]["knn"].append(median_time(functools.partial(knn.score, q), 1))
            times[n]["ae"].append(median_time(functools.partial(ae.score, q), 1, calls=50))
            times[n]["upd"].append(median_time(ae.update, 1, calls=5))
            times[n]["seq"].append(median_time(functools.partial(seq.score, q), 1, calls=5))
            times[n]["seq_upd"].append(median_time(seq.update, 1))
    names = {"knn": "knn_score_ms", "ae": "ae_score_ms", "upd": "ae_update_ms", "seq": "seq_ae_score_ms",
             "seq_upd": "seq_ae_update_ms"}
    return [{"archive_size": n, **{names[k]: 1e3 * statistics.median(v) for k, v in t.items()}}
            for n, t in times.items()]


def bench_novelty_fleet(runs: int = 100, dim: int = 100, archive: int = 1000, queries: int = 50, repeats: int = 5):
    """A fleet's AE novelty per generation (launcher=fleet): `runs` AE scorers at the paper's
    settings, each scored, fed and trained one at a time (as alone) against all together
    (novelty/together.py), alternated, medians: seconds per fleet generation. (kNN is not
    stacked: each run's scoring is one matmul already, and stacking 100 archives costs more
    copying than it saves.)"""
    from nsbench.novelty import AENovelty
    from nsbench.novelty.together import step_together

    rng = np.random.default_rng(0)
    scorers = [AENovelty(dim, hidden=(100,), sparsity=0.25, archive_size=archive, seed=s) for s in range(runs)]
    for s in scorers:
        s.add(rng.normal(size=(archive, dim)))
    gen = [rng.normal(size=(queries + 1, dim)) for _ in range(runs)]

    def alone():
        for s, b in zip(scorers, gen):
            s.score(b[:queries]), s.add(b), s.update()

    def together():
        step_together(scorers, [b[:queries] for b in gen], gen)
    alone(), together()  # warm-up
    t_alone, t_together = [], []
    for _ in range(repeats):
        t_alone.append(median_time(alone, 1))
        t_together.append(median_time(together, 1))
    a, t = statistics.median(t_alone), statistics.median(t_together)
    return {"kind": "ae", "runs": runs, "bc_dim": dim, "archive_size": archive, "hidden": [100], "steps": 5,
            "alone_s": a, "together_s": t, "together_over_alone": t / a}


def bench_seq_fleet(runs: int = 10, dim: int = 100, points: int = 50, archive: int = 1000, repeats: int = 3):
    """Would stacking pay for the sequence AE in a fleet? `runs` sequence AEs trained one at a
    time against one model trained on all their minibatches at once (runs x 100 rows): the
    arithmetic a stacked update would do, with one call sequence instead of `runs`, so its time
    bounds what stacking could save. A ratio near 1 means the GRU's arithmetic, not per-call
    overhead, is the cost, and a fleet gains nothing from stacking (it runs each alone)."""
    from nsbench.envs.behaviors import sample_steps
    from nsbench.novelty import SeqAENovelty

    rng = np.random.default_rng(0)
    data = rng.normal(size=(archive, dim))
    scorers = [SeqAENovelty(dim, sample_steps(1000, points), archive_size=archive, seed=s) for s in range(runs)]
    joined = SeqAENovelty(dim, sample_steps(1000, points), archive_size=archive, batch_size=100 * runs, seed=0)
    for s in [*scorers, joined]:
        s.add(data)

    def alone():
        for s in scorers:
            s.update()
    alone(), joined.update()  # warm-up
    t_alone, t_joined = [], []
    for _ in range(repeats):
        t_alone.append(median_time(alone, 1))
        t_joined.append(median_time(joined.update, 1))
    a, j = statistics.median(t_alone), statistics.median(t_joined)
    return {"kind": "seq_ae", "runs": runs, "bc_dim": dim, "points": points, "archive_size": archive, "steps": 5,
            "alone_s": a, "one_batch_s": j, "one_batch_over_alone": j / a}
