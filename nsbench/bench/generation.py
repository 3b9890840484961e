"""Whole generations of a real run, with its logging: the share outside evaluation, and memory."""

from __future__ import annotations

import os
import statistics

from nsbench.bench.timing import Stopwatch


def bench_generation(generations=40, workers=2, profile=None):
    """Whole generations of a real paper-setting HalfCheetah NSR-AE run (metrics, checkpoints
    and the Rerun recording as `python -m nsbench` writes them): the share outside evaluation.
    profile: a path for pyinstrument's text report of a separate, 10-generation run."""
    import tempfile

    import pandas as pd

    from nsbench.config.store import compose_config
    from nsbench.results import run_folder
    from nsbench.run.runner import run

    cfg = compose_config(["env=half_cheetah", "method=nsr_ae", "budget=paper", "quiet=true", "plot=false",
                          f"workers={workers}", f"generations={generations}"])
    watch = Stopwatch()
    with tempfile.TemporaryDirectory() as tmp:
        run(cfg, tmp, extra_callbacks=[watch])
        history = pd.read_csv(os.path.join(tmp, run_folder.METRICS_FILE))
    if profile:  # a second, shorter run: the sampler would take CPU from the timed one's workers
        from pyinstrument import Profiler  # the bench extra: pip install -e '.[bench]'

        profiler = Profiler()
        with tempfile.TemporaryDirectory() as tmp, profiler:
            run({**cfg, "generations": 10}, tmp)
        with open(profile, "w") as f:
            f.write(profiler.output_text(unicode=False, color=False, processor_options={"filter_threshold": 5e-4}))
    whole = watch.generation_seconds()[1:]  # generation 0 pays the workers' first episode set-up
    ev = history["eval_seconds"].to_numpy()[1:]
    gen, ev_med = statistics.median(whole), statistics.median(ev)
    rss = {f"rss_mib_gen{g}": watch.rss_mib[g - 1] for g in sorted({1, generations // 4, generations // 2, generations})}
    return {"generation_s": gen, "evaluation_s": ev_med,
            "non_evaluation_share": statistics.median((w - e) / w for w, e in zip(whole, ev)), **rss}
