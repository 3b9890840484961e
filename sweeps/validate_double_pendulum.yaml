# @package _global_
# Does nsbench reproduce the reference code? InvertedDoublePendulum, ES and NSR-AE, the paper's
# text and the authors' code (variant=authors: n = 100, alpha 0.001, sigma 0.01, a deterministic
# policy), 5 seeds. `make fig-validate` runs it for 251 generations (iteration 250 of both orders).
defaults:
  - override /env: inverted_double_pendulum
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/validate_double_pendulum/${budget.name}
  sweeper:
    params:
      method: es,nsr_ae
      variant: paper,authors
      seed: 0,1,2,3,4
