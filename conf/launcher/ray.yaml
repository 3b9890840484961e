# @package _global_
# Ray through hydra-ray-launcher (pip install -e ".[ray]", then pip install --no-deps
# hydra-ray-launcher==1.2.2; make installs both): a Ray started by the launcher on this machine,
# or a running cluster: hydra.launcher.ray.init.address=HOST:PORT (its head; scripts/engines.sh
# ray-up starts one on this machine and prints its address).
# num_cpus and object_store_memory are left to Ray (null): the launcher's own default of the
# latter made connecting to a running cluster fail ("object_store_memory must not be provided").
# A worker that dies is retried by Ray (max_retries) and resumes its run from the checkpoint.
defaults:
  - override /hydra/launcher: ray
workers: 1
hydra:
  launcher:
    ray:
      init:
        num_cpus: null
        object_store_memory: null
      remote:
        num_cpus: 1
