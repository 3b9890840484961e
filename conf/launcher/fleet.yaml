# @package _global_
# A sweep's grid points of one task stepped together in this one process (nsbench/run/fleet.py):
# each generation, every run's episodes in one evaluator call. With backend=mjx that is one
# batch of worlds on the GPU; on the CPU backends one set of worker processes for the sweep.
defaults:
  - override /hydra/launcher: nsbench_fleet
