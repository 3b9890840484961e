# @package _global_
# All cores of this machine: one job per core (hydra-joblib-launcher), one evaluation worker and
# one BLAS thread per job, so jobs never oversubscribe the cores.
defaults:
  - override /hydra/launcher: joblib
workers: 1
hydra:
  launcher:
    n_jobs: -1
    backend: loky
    prefer: processes
