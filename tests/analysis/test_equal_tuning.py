"""The equal-tuning section and figure (analysis/equal_tuning.py, fig_tuning.py) on studies and
runs whose answer is known."""

import pandas as pd

from nsbench.analysis import equal_tuning, fig_tuning

METHODS = ("es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae")


def record(values):
    return [{"number": i, "value": v, "params": {"es.lr": 0.01 * (i + 1)}} for i, v in enumerate(values)]


def runs(sweep, level):
    """Runs as tables.load gives them: make tuned's have no +sweep= name, only their folder."""
    return pd.DataFrame([{"env.name": "hopper", "method.name": m, "seed": s, "generation": g,
                          "sweep": None if sweep == "tuned" else sweep, "centre_return": level[m] + s,
                          "run_dir": f"/home/me/results/sweeps/{sweep}/quick/hopper/{m}/seed={s}"}
                         for m in METHODS for s in range(5) for g in range(10)])


def test_the_curve_is_the_best_so_far_and_the_chosen_trial_the_first_best():
    found = {("hopper", "es"): record([5.0, 9.0, 3.0, 9.0])}
    c = equal_tuning.curves(found)
    assert c["best so far"].tolist() == [5.0, 9.0, 9.0, 9.0] and c["trial"].tolist() == [1, 2, 3, 4]
    picked = equal_tuning.chosen(found).iloc[0]
    assert (picked["trials"], picked["best trial"], picked["configuration"]) == (4, 1, "es.lr=0.02")


def test_tuned_and_untuned_claims_are_judged_apart_on_their_own_seeds():
    tuned = runs("tuned", {"es": 100, "ns_knn": 100, "ns_ae": 200, "nsr_knn": 100, "nsr_ae": 100})
    untuned = runs("methods", {"es": 100, "ns_knn": 200, "ns_ae": 100, "nsr_knn": 100, "nsr_ae": 100})
    t = equal_tuning.claims(tuned, untuned).set_index(["settings", "comparison"])
    assert t.loc[("tuned", "NS-AE - NS-KNN"), "verdict"] == "holds"
    assert t.loc[("untuned", "NS-AE - NS-KNN"), "verdict"] == "fails"
    assert t.loc[("tuned", "NS-AE - NS-KNN"), "seeds"] == "5 paired"


def test_the_figure_draws_every_methods_curve_and_both_settings():
    found = {("hopper", m): record([1.0, 2.0 + i]) for i, m in enumerate(METHODS)}
    metrics = pd.concat([runs("tuned", dict.fromkeys(METHODS, 100)), runs("methods", dict.fromkeys(METHODS, 50))])
    fig, table = fig_tuning.make(metrics, studies=found)
    curve = table[table["panel"] == "curve"]
    assert curve.groupby("method")["best so far"].max().to_dict() == {m: 2.0 + i for i, m in enumerate(METHODS)}
    boxes = table[table["panel"] == "evaluation"]
    assert dict(zip(zip(boxes["x_value"], boxes["settings"]), boxes["mean"])) == {
        **{(m, "tuned"): 102.0 for m in METHODS}, **{(m, "untuned"): 52.0 for m in METHODS}}


def test_without_studies_the_section_says_what_to_run_and_an_unfinished_one_what_is_missing():
    assert "Not run" in "\n".join(equal_tuning.section(None, str))
    text = "\n".join(equal_tuning.section((pd.DataFrame(), pd.DataFrame(columns=["task"]), ["nsr_ae: 0 of 5"]), str))
    assert "Incomplete" in text and "nsr_ae: 0 of 5" in text
