# @package _global_
# Seconds per run: for tests and for trying a sweep end to end.
budget:
  name: smoke
  sweep_seeds: "0"
  method_seeds: "0"
  sweep_envs: inverted_pendulum,hopper
generations: 3
progress_every: 1
checkpoint_every: 2
env:
  max_episode_steps: 200   # the longest L the sweeps use
behavior:
  length: 10
es:
  population: 6
