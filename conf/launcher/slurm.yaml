# @package _global_
# SLURM through hydra-submitit-launcher (pip install -e ".[slurm]"). One task per grid point;
# set partition/account on the command line: hydra.launcher.partition=gpu ...
# A preempted job is requeued by submitit and resumes from its checkpoint (same run folder).
defaults:
  - override /hydra/launcher: submitit_slurm
workers: ${hydra:launcher.cpus_per_task}
hydra:
  launcher:
    timeout_min: 720
    cpus_per_task: 4
    mem_gb: 8
    nodes: 1
    tasks_per_node: 1
    max_num_timeout: 3
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
