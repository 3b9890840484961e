# @package _global_
# Pure novelty: w = 0 fixed. GRU sequence-autoencoder novelty (the paper's conjecture, Sec. VI; defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: seq_ae
  - /pressure: novelty
method:
  name: ns_seq_ae
