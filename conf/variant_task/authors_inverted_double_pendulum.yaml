# @package _global_
# The authors' InvertedDoublePendulum settings: n = 100, alpha = 0.001, sigma = 0.01.
es:
  population: 100
  lr: 0.001
  sigma: 0.01
