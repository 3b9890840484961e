# @package _global_
# make tune METHOD=es: tune es with Optuna (hydra/sweeper=nsbench_optuna), as many trials as
# every other method (hydra.sweeper.trials), each a run on the tuning seed 1000 that no evaluation
# (seeds 0-4) uses; objective: its final performance. The ranges are justified in space/*.yaml.
defaults:
  - space/es@hydra.sweeper.space
  - override /method: es
  - override /hydra/sweeper: nsbench_optuna
  - _self_
seed: 1000
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/tune/${budget.name}/${env.name}/${method.name}
  sweeper:
    trials: 20
    batch: 2
    seed: 0
