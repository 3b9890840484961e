# @package _global_
# Pure novelty: w = 0 fixed. kNN novelty (defaults: nsbench/config/novelty.py).
defaults:
  - /novelty: knn
  - optional /variant_novelty/knn@novelty: ${variant}  # the variant's knn options
  - /pressure: novelty
method:
  name: ns_knn
