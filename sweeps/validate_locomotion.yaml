# @package _global_
# Does nsbench reproduce the reference code? HalfCheetah and Hopper, ES and NSR-AE, the paper's
# text and the authors' code, 5 seeds. `make fig-validate` runs it for 251 generations (iteration 250).
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/validate_locomotion/${budget.name}
  sweeper:
    params:
      env: half_cheetah,hopper
      method: es,nsr_ae
      variant: paper,authors
      seed: 0,1,2,3,4
