"""Timing and memory probes shared by the bench's parts."""

from __future__ import annotations

import os
import statistics
import time

import numpy as np


def median_time(fn, repeats: int, calls: int = 1) -> float:
    """Median over `repeats` of the mean time of `calls` back-to-back calls (calls > 1 for
    sub-millisecond operations, whose single timings are mostly scheduler noise)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def tree_rss_mib(root: int | None = None) -> float:
    """Resident memory of a process and all its descendants (the run and its workers), Linux /proc."""
    root = os.getpid() if root is None else root
    parent, rss = {}, {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            parent[int(pid)], rss[int(pid)] = int(fields[1]), int(fields[21])
        except (OSError, IndexError, ValueError):
            continue  # gone, or unreadable
    tree, frontier = {root}, [root]
    while frontier:
        kids = [p for p, pp in parent.items() if pp in frontier and p not in tree]
        tree.update(kids)
        frontier = kids
    return sum(rss.get(p, 0) for p in tree) * os.sysconf("SC_PAGE_SIZE") / 2**20


class Stopwatch:
    """Callback, last in the list: wall time between generation ends (so the run's own
    logging, checkpoints and recording are inside) and the resident memory of the run."""

    def __init__(self):
        self.stamps, self.rss_mib, self.probe_s = [time.perf_counter()], [], []

    def on_generation(self, record) -> None:
        now = time.perf_counter()
        self.stamps.append(now)
        self.rss_mib.append(tree_rss_mib())
        self.probe_s.append(time.perf_counter() - now)  # the probe's own time, left out of the next generation

    def generation_seconds(self) -> np.ndarray:
        return np.diff(self.stamps) - np.r_[0.0, self.probe_s[:-1]]
