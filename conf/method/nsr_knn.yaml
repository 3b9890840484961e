# @package _global_
# Novelty + reward: w starts at 1 and adapts (k_max = pressure.patience). kNN novelty (defaults: nsbench/config/schema.py).
defaults:
  - /novelty: knn
  - /pressure: adaptive
method:
  name: nsr_knn
