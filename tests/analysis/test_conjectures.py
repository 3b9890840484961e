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


def test_a_buffer_that_changes_nothing_is_equivalent_and_a_better_sequence_ae_holds():
    # online = archive to within 1 (margin 10% of a span of 1000: 100); the sequence AE 200 better
    metrics = runs(lambda m, b, s: 100.0 + 10 * s + (0.5 * s if b == "online" else 0) + (200 if "seq" in m else 0))
    t = conjectures.table(metrics, span=1000.0)
    t = t.set_index(t["conjecture"].str[:2])
    assert t.loc["V-", "verdict"].startswith("equivalent") and t.loc["V-", "margin"] == pytest.approx(100.0)
    assert t.loc["V-", "difference"] == pytest.approx(1.0)  # mean over seeds of 0.5 s, NS and NSR pooled
    assert t.loc["VI", "verdict"] == "holds" and t.loc["VI", "difference"] == pytest.approx(200.0)
    assert t.loc["VI", "seeds"] == "5 paired"


def test_a_buffer_that_matters_is_not_equivalent_and_a_worse_sequence_ae_fails():
    def level(m, b, s):
        return 100.0 + s + (300 if b == "archive" else 0) - (50 + s if "seq" in m else 0)
    five = conjectures.table(runs(level), span=1000.0)
    rows = dict(zip(five["conjecture"].str[:2], five["verdict"]))
    # 5 seeds: the smallest two-sided p of an exact paired test is 2 * 2^-5 > 0.05, so no "different"
    assert rows["V-"] == "not shown equivalent" and rows["VI"] == "fails"
    six = conjectures.table(runs(level, seeds=range(6)), span=1000.0)
    assert dict(zip(six["conjecture"].str[:2], six["verdict"]))["V-"] == "different"


def test_without_anchors_the_equivalence_rows_decide_nothing_and_the_section_says_so():
    metrics = runs(lambda m, b, s: float(s))
    t = conjectures.table(metrics, span=None)
    assert (t.loc[t["conjecture"].str.startswith(("V-B", "beyond")), "verdict"] == "no margin: no anchors").all()
    text = "\n".join(conjectures.section((t, conjectures.means(metrics)), lambda df: df.to_string()))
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
