name: hopper
gym_id: Hopper-v5
max_episode_steps: 1000
bc: forward_offset_xz
trace: root_xz
trace_args: {}
kwargs: {}
paper_generations: 3000
early_stop_return: null   # end an episode once its return reaches this (the authors' IP: 5000)
