# @package _global_
# Where novelty matters: the five methods on nsbench's deceptive maze (env=point_maze), 5 seeds,
# every member's final position kept (behaviors.npz). `make fig-maze` runs it and draws it.
save_behaviors: true
hydra:
  mode: MULTIRUN
  sweep:
    dir: results/sweeps/maze/${budget.name}
  sweeper:
    params:
      env: point_maze
      method: es,ns_knn,ns_ae,nsr_knn,nsr_ae
      seed: 0,1,2,3,4
