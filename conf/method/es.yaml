# @package _global_
# Reward only: w = 1, no novelty.
defaults:
  - /pressure: reward
method:
  name: es
novelty: null
