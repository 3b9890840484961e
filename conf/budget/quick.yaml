# @package _global_
# A few minutes per run on 2 cores: long enough for ES to learn InvertedPendulum.
budget:
  name: quick
  sweep_seeds: "0,1,2"
  method_seeds: "0,1,2,3,4,5,6,7"   # claims 1-2: 8 paired seeds, the fewest at which Holm can decide every family (2a has 8 rows)
  sweep_envs: inverted_pendulum,inverted_double_pendulum,half_cheetah,hopper
  extra_envs: walker2d   # the methods sweep's task the paper left out
generations: 100
