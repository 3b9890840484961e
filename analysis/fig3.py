"""Fig 3: final performance vs sparsity level x hidden configuration, NS-AE (pure novelty), per task."""

from nsbench.analysis import plots
from nsbench.analysis.data import TASK_LABEL, final_per_run, tasks_in

SWEEPS = ["sparsity"]


def sparsity_boxes(metrics, method: str, title: str, final: str = "paper"):
    """Shared by Figs 3 and 4: one panel per task, boxes per sparsity, one colour per hidden config."""
    sub = metrics[metrics["method.name"] == method]
    finals = final_per_run(sub, ["env.name", "novelty.sparsity", "novelty.hidden", "seed"], final)
    panels = [(TASK_LABEL.get(t, t), finals[finals["env.name"] == t], "novelty.sparsity",
               "sparsity (fraction of code units kept)") for t in tasks_in(sub)]
    return plots.box_panels(panels, hue="novelty.hidden", title=title, final=final)


def make(metrics, reference=None, final="paper"):
    return sparsity_boxes(metrics, "ns_ae", "Fig 3: sparsity levels, NS-AE (pure novelty)", final)
