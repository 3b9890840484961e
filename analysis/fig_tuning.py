"""The tuning figure (make fig-tuning): per tuned task, (a) each method's tuning curve, the best
objective so far against trials (Optuna's TPE on the tuning seed 1000, the same number of trials
for every method), and (b) each method's final performance with its tuned configuration on the
evaluation seeds 0-4 beside its untuned one (the methods sweep). Verdicts: the report's section
"Equal tuning budgets" (analysis/equal_tuning.py)."""

import matplotlib.pyplot as plt
import pandas as pd

from nsbench.analysis import plots
from nsbench.analysis.data import METHOD_COLOR, METHOD_LABEL, PAPER_METHODS, final_per_run, task_label
from nsbench.analysis.equal_tuning import TUNED, curves, incomplete  # noqa: F401 (publish asks the figure whether it is whole)
from nsbench.core.final import FINAL_DEFINITIONS

SWEEPS = ["tuned", "methods"]
WANTS_STUDIES = True  # draw() passes the source's tuning studies


def settings_of(run_dirs: pd.Series) -> pd.Series:
    """'tuned' for an evaluation run of make tune's best configuration, 'untuned' for the methods
    sweep's. By folder: make tuned launches its runs without a +sweep= name."""
    return run_dirs.str.contains(f"sweeps/{TUNED}/", regex=False).map({True: "tuned", False: "untuned"})


def make(metrics, reference=None, final="paper", studies=None):
    c = curves(studies or {})
    f = final_per_run(metrics, ["env.name", "method.name", "seed"], final)  # each row keeps its run_dir
    tasks = sorted(c["env"].unique()) if len(c) else []
    fig, axes = plt.subplots(len(tasks), 2, figsize=(10, 3.6 * len(tasks)), squeeze=False)
    table = []
    for row, env in zip(axes, tasks):
        for method in PAPER_METHODS:
            m = c[(c["env"] == env) & (c["method"] == method)]
            row[0].step(m["trial"], m["best so far"], where="post", color=METHOD_COLOR[method],
                        label=f"{METHOD_LABEL[method]} ({len(m)} trials)")
            table += [{"panel": "curve", "task": env, "method": method, "trial": int(t), "value": v, "best so far": b}
                      for t, v, b in zip(m["trial"], m["value"], m["best so far"])]
        row[0].set(xlabel="trial", ylabel="best objective so far (seed 1000)",
                   title=f"(a) {task_label(env)}: tuning\n(a line not seen lies under another's)")
        row[0].legend(fontsize=7, **plots.BELOW(3))  # below the panel: inside, it covered the curves
        sub = f[f["env.name"] == env].assign(settings=lambda d: settings_of(d["run_dir"]))
        sub = sub[sub["method.name"].isin(PAPER_METHODS)]
        boxes = pd.DataFrame(plots.box_panel(row[1], "", sub, "method.name", "", "settings"))
        row[1].set_xticklabels([METHOD_LABEL.get(t.get_text(), t.get_text()) for t in row[1].get_xticklabels()])
        row[1].set(xlabel="method", title=f"(b) {task_label(env)}: evaluation seeds 0-4")
        table += boxes.assign(panel="evaluation", task=env).to_dict("records") if len(boxes) else []
    fig.suptitle(f"Equal tuning budgets\nfinal performance = {FINAL_DEFINITIONS[final]}", fontsize=9)
    fig.tight_layout()
    return fig, pd.DataFrame(table)
