# @package _global_
# Reward only: w = 1, no novelty.
method:
  name: es
novelty: null
pressure:
  initial: 1.0
  adapt: false
  delta: 0.05
  patience: 50
