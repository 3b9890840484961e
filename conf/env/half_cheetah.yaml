name: half_cheetah
gym_id: HalfCheetah-v5
max_episode_steps: 1000
bc: forward_offset_xz      # torso (x, z) from the start, x clipped at 0
trace: root_xz
trace_args: {}
kwargs: {}
paper_generations: 2000
early_stop_return: null   # end an episode once its return reaches this (the authors' IP: 5000)
