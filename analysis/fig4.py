"""Fig 4: final performance vs sparsity level x hidden configuration, NSR-AE (novelty + reward), per task."""

from nsbench.analysis.fig3 import sparsity_boxes

SWEEPS = ["sparsity"]


def make(metrics, reference=None, final="paper"):
    return sparsity_boxes(metrics, "nsr_ae", "Fig 4: sparsity levels, NSR-AE (novelty + reward); on a task where w never leaves 1 "
                          "every configuration runs as ES, so its boxes are alike", final)
