name: inverted_pendulum
gym_id: InvertedPendulum-v5
max_episode_steps: 1000
bc: joint_positions        # cart position, pole angle
trace: pole_tip_xz
trace_args: {pole_lengths: [0.6]}
kwargs: {}
paper_generations: 1000    # the authors' NS runs (ES/NSR used 500)
early_stop_return: null   # end an episode once its return reaches this (the authors' IP: 5000)
