"""The conjectures figure (make fig-conjectures): Hopper's final performance (a) with the AE's
behaviour buffer and without it (Sec. V-B), per method, and (b) the MLP AE against the GRU
sequence AE (Sec. VI), both with the buffer, for NS and NSR. The verdicts: the report's section
"The paper's conjectures" (analysis/conjectures.py)."""

from nsbench.analysis import plots
from nsbench.analysis.conjectures import finals

SWEEPS = ["conjectures"]


def make(metrics, reference=None, final="paper"):
    f = finals(metrics, final)
    f["buffer"] = f["novelty.buffer"].map({"archive": "buffer (1000)", "online": "none (online)"})
    f["method"] = f["method.name"].map(lambda m: "NSR" if m.startswith("nsr_") else "NS")
    f["autoencoder"] = f["novelty.kind"].map({"ae": "MLP AE", "seq_ae": "sequence AE"})
    panels = [("(a) Sec. V-B: the behaviour buffer dropped", f, "buffer", "the autoencoder's training set",
               "method.name"),
              ("(b) Sec. VI: a sequence autoencoder", f[f["novelty.buffer"] == "archive"], "method",
               "method (both with the buffer)", "autoencoder")]
    return plots.box_panels(panels, hue=None, title="The paper's conjectures on Hopper", final=final)
