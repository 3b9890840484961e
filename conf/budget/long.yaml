# @package _global_
# Where the authors' AE methods pull ahead of ES on HalfCheetah (their iterations 250-500): 500
# generations, 7 seeds, HalfCheetah and Hopper. 7, not 5: with n paired seeds the exact test's
# smallest p is 2^-n, and Holm multiplies it by the family's size, so 5 seeds can decide no family
# of claims 1-2 here (sizes 2, 4, 2) and 7 can decide all of them. The methods sweep is 70 runs,
# about 7 hours with 2 jobs on 2 cores; checkpoints every 10 generations, so it runs in pieces (the same
# command resumes). It defines the methods sweep only (budget.sweeps): the report judges claims 1-2.
budget:
  name: long
  sweep_seeds: "0,1,2,3,4"   # the grid sweeps' seeds: part of a run's identity (budget.sweep_seeds), kept as the first runs had it
  method_seeds: "0,1,2,3,4,5,6"
  sweep_envs: half_cheetah,hopper
  sweeps: methods
generations: 500
