# @package _global_
# Fig 5 (a, b): Hopper, sequence length L for kNN and AE novelty (NS and NSR), over seeds.
defaults:
  - override /env: hopper
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/seq_length/${budget.name}
  sweeper:
    params:
      method: ns_knn,nsr_knn,ns_ae,nsr_ae
      behavior.length: 50,100,200
      seed: ${budget.sweep_seeds}
