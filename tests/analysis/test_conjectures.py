"""The conjectures section and figure (analysis/conjectures.py, fig_conjectures.py) on runs whose
answer is known: which arms each row compares, pooled per seed, and the verdict it reaches."""

import pandas as pd
import pytest

from nsbench.analysis import conjectures, fig_conjectures

KIND = {"ns_ae": "ae", "nsr_ae": "ae", "ns_seq_ae": "seq_ae", "nsr_seq_ae": "seq_ae"}


def runs(level, seeds=range(5), gens=10) -> pd.DataFrame:
    """level(method, buffer, seed) -> the run's centre return at every generation."""
    return pd.DataFrame([{"env.name": "hopper", "method.name": m, "novelty.kind": KIND[m], "novelty.buffer": b,
                          "seed": s, "generation": g, "centre_return": level(m, b, s),
                          "run_dir": f"/r/{m},{b},{s}"}
                         for m in KIND for b in ("archive", "online") for s in seeds for g in range(gens)])


def test_each_row_compares_its_own_arms_and_reaches_the_known_verdict():
    # the AE's buffer changes almost nothing (0.5 s), the sequence AE's a lot (+60: its own row,
    # "beyond"); the sequence AE is 200 better than the MLP AE with the buffer
    def level(m, b, s):
        online = b == "online"
        return 100.0 + 10 * s + (0.5 * s if online and "seq" not in m else 0) + (60 if online and "seq" in m else 0) \
            + (200 if "seq" in m else 0)
    t = conjectures.table(runs(level), random=20.0)
    t = t.set_index(t["conjecture"].str.split(":").str[0])
    assert t.loc["V-B", "verdict"].startswith("equivalent") and t.loc["V-B", "runs"] == "10 vs 10"
    assert t.loc["V-B", "margin"] == pytest.approx(0.1 * (120.0 - 20.0))  # a tenth of the buffer AE's gain
    assert t.loc["V-B", "difference"] == pytest.approx(1.0)  # mean over seeds of 0.5 s, NS and NSR pooled
    assert t.loc["VI", "verdict"] == "holds" and t.loc["VI", "difference"] == pytest.approx(200.0)
    assert t.loc["VI", "seeds"] == "5 paired"
    assert t.loc["beyond", "difference"] == pytest.approx(60.0) and t.loc["beyond", "verdict"] == "not shown equivalent"


def test_a_buffer_that_matters_is_not_equivalent_and_a_worse_sequence_ae_fails():
    def level(m, b, s):
        return 100.0 + s + (300 if b == "archive" else 0) - (50 + s if "seq" in m else 0)
    five = conjectures.table(runs(level), random=0.0)
    rows = dict(zip(five["conjecture"].str[:2], five["verdict"]))
    # 5 seeds: the smallest two-sided p of an exact paired test is 2 * 2^-5 > 0.05, so no "different"
    assert rows["V-"] == "not shown equivalent" and rows["VI"] == "fails"
    six = conjectures.table(runs(level, seeds=range(6)), random=0.0)
    assert dict(zip(six["conjecture"].str[:2], six["verdict"]))["V-"] == "different"


def test_the_split_shows_what_ns_and_nsr_each_add_to_a_pooled_row():
    metrics = runs(lambda m, b, s: 100.0 + (40 + s if b == "online" and m.startswith("ns_") else 0))
    metrics["w"] = [0.0 if m.startswith("ns_") else 0.95 for m in metrics["method.name"]]
    split = conjectures.per_method(metrics).set_index(["conjecture", "method"])
    assert split.loc[("V-B", "NS"), "mean difference"] == pytest.approx(42.0)
    assert split.loc[("V-B", "NSR"), "mean difference"] == 0.0 and split.loc[("V-B", "NSR"), "lowest w"] == 0.95
    assert (split.loc[("V-B", "NS"), "smallest"], split.loc[("V-B", "NS"), "largest"]) == (40.0, 44.0)


def test_without_anchors_the_equivalence_rows_decide_nothing_and_the_section_says_so():
    metrics = runs(lambda m, b, s: float(s))
    t = conjectures.table(metrics, random=None)
    assert (t.loc[t["conjecture"].str.startswith(("V-B", "beyond")), "verdict"] == "no margin: no anchors").all()
    text = "\n".join(conjectures.section((t, conjectures.per_method(metrics), conjectures.means(metrics)),
                                         lambda df: df.to_string()))
    assert "The paper's conjectures" in text and "no margin" in text
    assert "Not run" in "\n".join(conjectures.section(None, str))


def test_the_figure_shows_each_buffer_per_method_and_each_autoencoder_per_pressure():
    metrics = runs(lambda m, b, s: 100.0 * list(KIND).index(m) + (1000 if b == "online" else 0) + s)
    fig, table = fig_conjectures.make(metrics)
    a = table[table["panel"].str.startswith("(a)")]
    assert set(zip(a["x_value"], a["method.name"])) == {(b, m) for b in ("buffer (1000)", "none (online)") for m in KIND}
    b = table[table["panel"].str.startswith("(b)")]
    means = dict(zip(zip(b["x_value"], b["autoencoder"]), b["mean"]))
    assert means == {("NS", "MLP AE"): 2.0, ("NSR", "MLP AE"): 102.0, ("NS", "sequence AE"): 202.0,
                     ("NSR", "sequence AE"): 302.0}  # panel (b): the buffer runs only
