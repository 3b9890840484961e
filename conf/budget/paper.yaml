# @package _global_
# The paper's protocol: per-task generations of the authors' runs, 5 seeds, n = 50.
budget:
  name: paper
  sweep_seeds: "0,1,2,3,4"
  method_seeds: "0,1,2,3,4"
  sweep_envs: inverted_pendulum,inverted_double_pendulum,half_cheetah,hopper
  extra_envs: walker2d   # the methods sweep's task the paper left out
generations: ${env.paper_generations}
