# @package _global_
# Pure novelty: w = 0 fixed. k-sparse autoencoder novelty (defaults: nsbench/config/schema.py).
defaults:
  - /novelty: ae
  - /pressure: novelty
method:
  name: ns_ae
