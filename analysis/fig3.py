"""Fig 3: final performance vs sparsity level x hidden configuration, NS-AE (pure novelty), per task."""

from analysis import plots
from analysis.data import TASK_LABEL, final_per_run, tasks_in

SWEEPS = ["sparsity"]
METHOD = "ns_ae"


def make(metrics, reference=None):
    sub = metrics[metrics["method.name"] == METHOD]
    finals = final_per_run(sub, ["env.name", "novelty.sparsity", "novelty.hidden", "seed"])
    panels = [(TASK_LABEL.get(t, t), finals[finals["env.name"] == t], "novelty.sparsity",
               "sparsity (fraction of code units kept)") for t in tasks_in(sub)]
    return plots.box_panels(panels, hue="novelty.hidden",
                            title="Fig 3: sparsity levels, NS-AE (pure novelty)")
