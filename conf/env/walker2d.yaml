name: walker2d
gym_id: Walker2d-v5
max_episode_steps: 1000
bc: forward_offset_xz   # rootx/rootz are qpos[0:2], as in Hopper and HalfCheetah
trace: root_xz
trace_args: {}
kwargs: {}
paper_generations: 2000  # the authors' Walker2d runs: max_iter 2000 (the paper shows none of them)
early_stop_return: null
