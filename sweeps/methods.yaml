# @package _global_
# Figs 1-2: all five methods on every task, over seeds (AE: hidden [100], sparsity 0.25).
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/methods/${budget.name}
  sweeper:
    params:
      env: ${budget.sweep_envs}
      method: es,ns_knn,ns_ae,nsr_knn,nsr_ae
      seed: ${budget.method_seeds}
