"""Fig 1: learning curves with pure novelty (w = 0): NS-KNN vs NS-AE, one panel per task."""

from nsbench.analysis import plots
from nsbench.analysis.data import tasks_in

SWEEPS = ["methods"]
METHODS = ["ns_knn", "ns_ae"]


def make(metrics, reference=None):
    return plots.learning_curves(metrics, METHODS, tasks_in(metrics),
                                 "Fig 1: pure novelty search (w = 0)", reference)
