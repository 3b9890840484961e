# @package _global_
# The authors' InvertedDoublePendulum settings: n = 100, alpha = 0.001, sigma = 0.01, and a
# deterministic policy ("stochastic": false in their cc_es_dp.json and every run's config.json).
es:
  population: 100
  lr: 0.001
  sigma: 0.01
policy:
  stochastic: false
  centre_action: mean
