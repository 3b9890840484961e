# @package _global_
# Novelty + reward: w starts at 1 and adapts (k_max = pressure.patience). kNN novelty (defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: knn
  - optional /variant_novelty/knn@novelty: ${variant}  # the variant's knn options
  - /pressure: adaptive
method:
  name: nsr_knn
