# @package _global_
# The authors' InvertedPendulum: episodes capped at 5000 steps and stopped at return 5000.
# (Their ES and NSR runs lasted 500 iterations, NS 1000: at budget=paper pass generations=500 for ES/NSR.)
env:
  max_episode_steps: 5000
  early_stop_return: 5000
