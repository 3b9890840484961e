# @package _global_
# Novelty + reward: w starts at 1 and adapts (k_max = pressure.patience). k-sparse autoencoder novelty (defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: ae
  - optional /variant_novelty/ae@novelty: ${variant}  # the variant's ae options
  - /pressure: adaptive
method:
  name: nsr_ae
