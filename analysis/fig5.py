"""Fig 5: Hopper ablations, final performance: (a) L with kNN, (b) L with AE, (c) archive size
with kNN, (d) behaviour-buffer size with AE. NS and NSR runs pooled, as in the authors' plot,
each seed's point coloured by method."""

from nsbench.analysis import plots
from nsbench.analysis.data import final_per_run

SWEEPS = ["seq_length", "archive_size"]


def make(metrics, reference=None, final="paper"):
    """Runs are told apart by the sweep that launched them (tables.load's `sweep` column)."""
    keys = ["env.name", "method.name", "behavior.length", "novelty.archive_size", "novelty.kind", "seed", "sweep"]
    finals = final_per_run(metrics, keys, final)
    seq = finals[finals["sweep"] == "seq_length"]
    arch = finals[finals["sweep"] == "archive_size"]
    panels = [("(a) sequence length, kNN", seq[seq["novelty.kind"] == "knn"], "behavior.length", "sequence length L"),
              ("(b) sequence length, AE", seq[seq["novelty.kind"] == "ae"], "behavior.length", "sequence length L"),
              ("(c) archive size, kNN", arch[arch["novelty.kind"] == "knn"], "novelty.archive_size", "archive size"),
              ("(d) buffer size, AE", arch[arch["novelty.kind"] == "ae"], "novelty.archive_size",
               "behaviour-buffer size")]
    return plots.box_panels(panels, hue="method.name", title="Fig 5: Hopper ablations (NS and NSR pooled)",
                            final=final)
