# @package _global_
# A few minutes per run on 2 cores: long enough for ES to learn InvertedPendulum.
budget:
  name: quick
  sweep_seeds: "0,1,2"
  method_seeds: "0,1,2,3,4"   # claims 1-2 compare single methods: the report gates verdicts at 5 seeds
  sweep_envs: inverted_pendulum,inverted_double_pendulum,half_cheetah,hopper
  extra_envs: walker2d   # the methods sweep's task the paper left out
generations: 100
