"""Fig 2: learning curves with novelty + reward: ES vs NSR-KNN vs NSR-AE, one panel per task."""

from nsbench.analysis import plots
from nsbench.analysis.data import tasks_in

SWEEPS = ["methods"]
METHODS = ["es", "nsr_knn", "nsr_ae"]


def make(metrics, reference=None):
    return plots.learning_curves(metrics, METHODS, tasks_in(metrics),
                                 "Fig 2: novelty + reward, adaptive pressure (NSR runs as ES until its w "
                                 "first leaves 1)", reference)
