# @package _global_
# Figs 3-4: NS-AE and NSR-AE over sparsity x hidden configuration, per task, over seeds.
# Tasks and seeds come from the budget (budget.sweep_envs, budget.sweep_seeds).
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/sparsity/${budget.name}
  sweeper:
    params:
      env: ${budget.sweep_envs}
      method: ns_ae,nsr_ae
      novelty.sparsity: 0.25,0.5,1.0
      novelty.hidden: "[50],[100],[100,50]"
      seed: ${budget.sweep_seeds}
