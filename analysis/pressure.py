"""When NSR's reward weight w first leaves 1, run by run (claim 2's mechanism). NSR starts at w = 1,
reward only, and lowers w by pressure.delta only after pressure.patience generations without a new
best return, so until then an NSR run is an ES run: a budget that ends before w moves cannot
tell NSR from ES, whatever its seeds."""

from __future__ import annotations

import pandas as pd
from nsbench.analysis.data import METHOD_LABEL, task_label, tasks_in

NSR = ("nsr_knn", "nsr_ae")


def table(methods: pd.DataFrame) -> pd.DataFrame:
    """Per task and NSR method: runs, in how many w fell below 1, the first generation it did
    (median and range over those runs), the share of each run's generations spent below 1 (median
    and range over all runs: a run that leaves 1 once, late, is still almost an ES run), the lowest w
    any run reached, and w at each run's last generation (median: w rises again with each new best)."""
    nsr = methods[methods["method.name"].isin(NSR)] if len(methods) else methods
    rows = []
    for task in tasks_in(nsr) if len(nsr) else []:
        for method in NSR:
            runs = nsr[(nsr["env.name"] == task) & (nsr["method.name"] == method)]
            if not len(runs):
                continue
            first, last, below, lowest = [], [], [], float(runs["w"].min())
            for _, run in runs.sort_values("generation").groupby("run_dir", sort=True):
                moved = run.loc[run["w"] < 1, "generation"]
                if len(moved):
                    first.append(int(moved.iloc[0]))
                last.append(float(run["w"].iloc[-1]))
                below.append(100 * float((run["w"] < 1).mean()))
            rows.append({"task": task_label(task), "method": METHOD_LABEL.get(method, method),
                         "runs": len(last), "w left 1 in": len(first),
                         "first generation (median)": float(pd.Series(first).median()) if first else None,
                         "first generation (range)": f"{min(first)}-{max(first)}" if first else "-",
                         "generations with w < 1 (median, range)":
                             f"{pd.Series(below).median():.0f}% ({min(below):.0f}-{max(below):.0f}%)",
                         "lowest w": lowest, "w at the end (median)": float(pd.Series(last).median())})
    return pd.DataFrame(rows)


def section(t: pd.DataFrame | None, md) -> list[str]:
    if t is None or not len(t):
        return []
    return ["## When NSR's reward weight w first leaves 1", "",
            "An NSR run is an ES run until w falls (after `pressure.patience` generations without a new best "
            "return), so claim 2's differences can leave 0 only in the runs where it has.", "", md(t), ""]
