# @package _global_
# Figs 1-2: all five methods on every task, over seeds (AE: hidden [100], sparsity 0.25); budget.extra_envs
# adds tasks the paper did not show (quick, paper: Walker2d), drawn in a row of their own and judged apart.
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/methods/${budget.name}
  sweeper:
    params:
      env: ${nsbench_tasks:${budget.sweep_envs},${oc.select:budget.extra_envs,''}}  # sweep_envs, then extra_envs
      method: es,ns_knn,ns_ae,nsr_knn,nsr_ae
      seed: ${budget.method_seeds}
