# @package _global_
# Novelty + reward: w starts at 1 and adapts (k_max = patience).
method:
  name: nsr_knn
novelty:
  kind: knn
  k: 10
  archive_size: 1000       # FIFO archive of the most recent behaviours
  metric: euclidean        # euclidean (the authors' code) | sqeuclidean (Eq. 2 as printed)
pressure:
  initial: 1.0
  adapt: true
  delta: 0.05
  patience: 50
