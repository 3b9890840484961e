# @package _global_
# The paper's two untested conjectures, on Hopper over 5 seeds (`make fig-conjectures` draws them):
# Sec. V-B, "the behavior buffer can also be dropped" (novelty.buffer=online: the AE trains on this
# generation alone), and Sec. VI, that a sequence model encodes behaviours better (ns_seq_ae,
# nsr_seq_ae: a GRU autoencoder that masks the points after an episode's end). The grid crosses
# both, so the sequence AE is also tried without a buffer.
defaults:
  - override /env: hopper
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/conjectures/${budget.name}
  sweeper:
    params:
      method: ns_ae,nsr_ae,ns_seq_ae,nsr_seq_ae
      novelty.buffer: archive,online
      seed: ${budget.method_seeds}
