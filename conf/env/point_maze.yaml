# nsbench's deceptive maze (nsbench/envs/point_maze.py, assets/point_maze.xml): a point mass in a
# U-shaped cup whose closed side faces the goal; a return above 0 means it reached the goal.
name: point_maze
gym_id: NSBenchPointMaze-v0
max_episode_steps: 250     # 12.5 s: the way round the cup takes about 7 s at full thrust
bc: position_xy            # where the point mass is, at L points
trace: root_xy
trace_args: {}
kwargs: {}
paper_generations: 300     # not a task of the paper: the budget make fig-maze uses
early_stop_return: null
