"""The novelty sections of the schema, one per kind (group novelty=KIND): what each scorer in
nsbench/novelty/ takes. schema.py explains the conventions (`key`, `added=`)."""

from __future__ import annotations

from dataclasses import dataclass

from nsbench.config.checks import Bool, Choice, Int, Layers, Num, Optional
from nsbench.config.fields import key
from nsbench.novelty.base import MASKS
from nsbench.novelty.knn import METRICS as KNN_METRICS


@dataclass
class KNNNovelty:  # group novelty=knn
    kind: str = key("knn", Choice(("knn",)), "novelty kind")
    k: int = key(10, Int(1), "neighbours averaged")
    archive_size: int = key(1000, Int(1), "FIFO archive of the most recent behaviours (at least k)")
    metric: str = key("euclidean", Choice(KNN_METRICS), "euclidean (the authors' code) or sqeuclidean (Eq. 2)")
    sequential: bool = key(False, Bool(), "the authors' order: each member scored, then archived, before the next "
                           "(+eps members first), so later members see earlier ones", added="0.2")
    zero_until_k: bool = key(False, Bool(), "the authors' rule: novelty 0 until more than k behaviours were ever "
                             "archived (default: the mean over those there are)", added="0.2")


@dataclass
class AENovelty:  # group novelty=ae
    kind: str = key("ae", Choice(("ae",)), "novelty kind")
    hidden: list = key([100], Layers(), "encoder layers; the code layer is the last")
    sparsity: float = key(0.25, Num(0, 1, lo_open=True), "fraction of code units kept per sample")
    archive_size: int = key(1000, Int(1), "FIFO archive of behaviours the AE trains on (the behaviour buffer)")
    buffer: str = key("archive", Choice(("archive", "online")), "archive: the behaviour buffer of archive_size; online: "
                      "none, the AE trains on this generation's members and centre alone (Sec. V-B)", added="0.5")
    batch_size: int = key(100, Int(1), "minibatch size")
    lr: float = key(0.001, Num(0, lo_open=True), "Adam learning rate")
    steps_per_generation: int = key(5, Int(1), "Adam minibatch steps per generation")
    epochs_per_generation: int = key(None, Optional(Int(1)), "set: passes over the archive instead (authors: 1, 5)")
    reset_optimizer: bool = key(False, Bool(), "a fresh Adam every generation")
    reset_per_pass: bool = key(False, Bool(), "a fresh Adam for every pass over the archive (the authors' code)",
                               added="0.2")
    batch_order: str = key("random", Choice(("random", "fixed")),
                           "random minibatches; fixed: passes in stored order (the authors'; needs "
                           "epochs_per_generation)", added="0.2")
    loss: str = key("sse", Choice(("sse", "mse")), "sse: squared error summed over the BC (the paper); mse: "
                    "mean over the BC and the batch (the authors' code)", added="0.2")
    mask: str = key("topk", Choice(MASKS),
                    "topk: the ceil(sparsity Z) largest code units per sample; authors: the floor(sparsity Z) "
                    "smallest, and on a batch the union of every row's (a defect)", added="0.2")
    archive_policy: str = key("fifo", Choice(("fifo", "first")),
                              "fifo: the most recent behaviours; first: the first archive_size ever seen, frozen "
                              "once full (behaviors[:1000] in the authors' code: a defect)", added="0.2")
    archive_order: str = key("interleaved", Choice(("interleaved", "mirrored")),
                             "the order a generation enters the archive: interleaved (+eps_j, -eps_j pairs, then the "
                             "centre) or mirrored (every +eps member, every -eps member, then the centre: the "
                             "authors' code); decides which members a first-policy buffer keeps", added="0.4")


@dataclass
class SeqAENovelty:  # group novelty=seq_ae
    kind: str = key("seq_ae", Choice(("seq_ae",)), "novelty kind")
    hidden: int = key(64, Int(1), "GRU units of the encoder and the decoder; the code is the encoder's last state")
    lengths: str = key("episode", Choice(("episode", "fixed")),
                       "episode: the points after an episode's end are masked (needs behavior.sampling=horizon); "
                       "fixed: all L points, an early end's held last point included, as the MLP autoencoder reads them")
    archive_size: int = key(1000, Int(1), "FIFO behaviour buffer the sequence AE trains on")
    buffer: str = key("archive", Choice(("archive", "online")), "archive: the behaviour buffer of archive_size; "
                      "online: none, it trains on this generation's members and centre alone")
    batch_size: int = key(100, Int(1), "minibatch size")
    lr: float = key(0.001, Num(0, lo_open=True), "Adam learning rate")
    steps_per_generation: int = key(5, Int(1), "Adam minibatch steps per generation")


NOVELTY_KINDS = {"knn": KNNNovelty, "ae": AENovelty, "seq_ae": SeqAENovelty}
