# @package _global_
# Ray through hydra-ray-launcher (pip install -e ".[ray]"): a local Ray started by the launcher,
# or an existing cluster with hydra.launcher.ray.init.address=ray://host:10001
defaults:
  - override /hydra/launcher: ray
workers: 1
hydra:
  launcher:
    ray:
      init:
        num_cpus: null
      remote:
        num_cpus: 1
