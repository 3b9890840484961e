# @package _global_
# Novelty + reward: w starts at 1 and adapts (k_max = pressure.patience). GRU sequence-autoencoder novelty (the paper's conjecture, Sec. VI; defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: seq_ae
  - /pressure: adaptive
method:
  name: nsr_seq_ae
