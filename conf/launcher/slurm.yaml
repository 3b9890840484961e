# @package _global_
# SLURM through hydra-submitit-launcher (pip install -e ".[slurm]"), with nsbench's checks before it
# submits (hydra_plugins/nsbench_slurm_launcher): one array task per grid point, none for a point
# already complete; resources no node of the partition has are refused in one line.
# A run uses one CPU (workers=1: its episodes in one process); more workers per run:
#   hydra.launcher.cpus_per_task=4 workers=4. Partition/account: hydra.launcher.partition=gpu ...
# Preemption (SIGTERM, or submitit's USR2 before the time limit): the run stops after its
# generation, checkpointed, and the requeued job resumes it in the same run folder.
defaults:
  - override /hydra/launcher: submitit_slurm
workers: ${hydra:launcher.cpus_per_task}
hydra:
  launcher:
    _target_: hydra_plugins.nsbench_slurm_launcher.slurm_launcher.NsbenchSlurmLauncher
    timeout_min: 720
    cpus_per_task: 1
    mem_gb: 2
    nodes: 1
    tasks_per_node: 1
    max_num_timeout: 3
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
