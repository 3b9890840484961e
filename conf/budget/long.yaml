# @package _global_
# Where the authors' AE methods pull ahead of ES on HalfCheetah (their iterations 250-500): 500
# generations, 5 seeds, HalfCheetah and Hopper. The methods sweep is 50 runs, about 8 hours on
# 2 cores; checkpoints every 10 generations, so it runs in pieces (the same command resumes).
budget:
  name: long
  sweep_seeds: "0,1,2,3,4"
  method_seeds: "0,1,2,3,4"
  sweep_envs: half_cheetah,hopper
generations: 500
