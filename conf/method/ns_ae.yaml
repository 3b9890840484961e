# @package _global_
# Pure novelty: w = 0 fixed. k-sparse autoencoder novelty (defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: ae
  - optional /variant_novelty/ae@novelty: ${variant}  # the variant's ae options
  - /pressure: novelty
method:
  name: ns_ae
