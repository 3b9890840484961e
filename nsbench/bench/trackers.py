"""What tracker=[tensorboard,mlflow,wandb] costs a generation: each sink's logging of one
metrics row, beside the whole HalfCheetah generation it follows, measured in the same run."""

from __future__ import annotations

import statistics
import time


class _Writer:
    """The run writer as the trackers see it: the row it last wrote."""

    def __init__(self, git_commit):
        self.info, self.last_row = {"git_commit": git_commit}, None


def bench_trackers(generations=6, workers=2):
    """A real HalfCheetah NSR-AE run at the paper's settings for its generation time, then every
    one of its metrics rows logged to each sink (medians; the sinks' one-off start apart)."""
    import tempfile
    from pathlib import Path

    import pandas as pd

    from nsbench.config import config_hash
    from nsbench.config.store import compose_config
    from nsbench.results import run_folder
    from nsbench.run.runner import run
    from nsbench.run.trackers import Trackers, check

    base = ["env=half_cheetah", "method=nsr_ae", "budget=paper", "quiet=true", "plot=false", "rerun=off",
            f"workers={workers}", f"generations={generations}"]
    cfg = compose_config(base)
    row = {}
    with tempfile.TemporaryDirectory() as tmp:
        run(cfg, Path(tmp) / "runs" / "timed")
        history = pd.read_csv(Path(tmp) / "runs" / "timed" / run_folder.METRICS_FILE)
        generation_s = statistics.median(history["generation_seconds"].to_numpy()[1:])
        row.update(generations=generations, generation_s=generation_s)
        rows = history.to_dict("records") * 5  # more rows than generations: steadier medians
        for name in ("tensorboard", "mlflow", "wandb"):
            tracked = compose_config(base + [f"tracker=[{name}]"])
            check(tracked)
            writer = _Writer(None)
            t0 = time.perf_counter()
            sinks = Trackers(tracked, Path(tmp) / "runs" / name, writer, config_hash(tracked), history=[])
            row[f"{name}_start_s"] = time.perf_counter() - t0
            times = []
            for g, r in enumerate(rows):
                writer.last_row = {**r, "generation": g}
                t0 = time.perf_counter()
                sinks.on_generation(None)
                times.append(time.perf_counter() - t0)
            sinks.finish("interrupted")  # no artifacts: only the logging is timed
            row[f"{name}_log_s"] = statistics.median(times)
            row[f"{name}_share"] = row[f"{name}_log_s"] / generation_s
    row["all_share"] = sum(row[f"{n}_share"] for n in ("tensorboard", "mlflow", "wandb"))
    return row
