# @package _global_
# submitit's local executor (pip install -e ".[slurm]"): the SLURM code path, on this machine.
defaults:
  - override /hydra/launcher: submitit_local
workers: 1
hydra:
  launcher:
    timeout_min: 600
    cpus_per_task: 1
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
