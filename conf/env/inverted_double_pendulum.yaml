name: inverted_double_pendulum
gym_id: InvertedDoublePendulum-v5
max_episode_steps: 1000
bc: joint_positions        # cart position, pole and pole2 angles
trace: pole_tip_xz
trace_args: {pole_lengths: [0.6, 0.6]}
kwargs: {}
paper_generations: 2000
early_stop_return: null   # end an episode once its return reaches this (the authors' IP: 5000)
