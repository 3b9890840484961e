# @package _global_
# Does nsbench reproduce the reference code? InvertedPendulum, ES and NSR-AE, the paper's text
# and the authors' code (variant=authors: 5000-step episodes), 5 seeds. `make fig-validate`
# runs it for 301 generations (iteration 300 of either centre order) and draws it against the authors' logged runs.
defaults:
  - override /env: inverted_pendulum
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/validate_pendulum/${budget.name}
  sweeper:
    params:
      method: es,nsr_ae
      variant: paper,authors
      seed: 0,1,2,3,4
