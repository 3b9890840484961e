# @package _global_
# Fig 5 (c, d): Hopper, kNN archive size and AE behaviour-buffer size (NS and NSR), over seeds.
defaults:
  - override /env: hopper
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/archive_size/${budget.name}
  sweeper:
    params:
      method: ns_knn,nsr_knn,ns_ae,nsr_ae
      novelty.archive_size: 200,500,1000
      seed: ${budget.sweep_seeds}
