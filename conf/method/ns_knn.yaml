# @package _global_
# Pure novelty: w = 0 fixed. kNN novelty (defaults: nsbench/config/schema.py).
defaults:
  - /novelty: knn
  - /pressure: novelty
method:
  name: ns_knn
