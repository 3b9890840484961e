"""One declaration of the metrics: what the trainer computes is what the writer, curve and
recorder name."""

import numpy as np

from nsbench.core.metrics import COLUMNS, PANELS, TIMING, summarize
from nsbench.core.records import GenerationRecord, Rollouts
from nsbench.run.progress import ProgressLine


def _centre():
    return Rollouts(np.array([5.0]), np.zeros((1, 2)), np.zeros((1, 2, 2)), np.array([10]), np.zeros((1, 1)),
                    np.zeros((1, 1)), np.ones(1))


def test_summarize_gives_every_declared_metric_but_the_writers_wall_time():
    m = summarize(3, 100, _centre(), np.array([1.0, np.nan, 3.0]), np.array([0.5, 9.0, 1.5]),
                  np.array([False, True, False]), 0.8, None, 5.0, 0.1, 0.2)
    assert tuple(m) == tuple(c for c in COLUMNS if c != "wall_time")
    assert m["pop_return_mean"] == 2.0 and m["novelty_max"] == 1.5 and m["nonfinite_members"] == 1
    assert np.isnan(m["model_loss"]) and set(TIMING) <= set(COLUMNS)
    no_novelty = summarize(0, 1, _centre(), np.ones(2), None, np.zeros(2, bool), 1.0, None, 5.0, 0.0, 0.0)
    assert np.isnan(no_novelty["novelty_mean"]) and np.isnan(no_novelty["novelty_max"])


def test_the_panels_name_declared_metrics_and_the_progress_line_reads_them(caplog):
    assert {n for names in PANELS.values() for n in names} <= set(COLUMNS)
    m = summarize(0, 1000, _centre(), np.ones(2), np.ones(2), np.zeros(2, bool), 1.0, 0.5, 5.0, 0.0, 0.0)
    with caplog.at_level("INFO", logger="nsbench"):
        ProgressLine(1).on_generation(GenerationRecord(0, m, None, None, None, None))
    assert "gen     1/1 | centre       5.0" in caplog.text and "novelty 1" in caplog.text
