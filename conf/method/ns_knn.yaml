# @package _global_
# Pure novelty: w = 0 fixed.
method:
  name: ns_knn
novelty:
  kind: knn
  k: 10
  archive_size: 1000       # FIFO archive of the most recent behaviours
  metric: euclidean        # euclidean (the authors' code) | sqeuclidean (Eq. 2 as printed)
pressure:
  initial: 0.0
  adapt: false
  delta: 0.05
  patience: 50
