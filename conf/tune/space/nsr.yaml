# @package hydra.sweeper.space
# The adaptive reward pressure: t_max (patience) around the paper's 50 generations, and delta_w
# around its 0.05 (steps of 0.01 from 0.01 to 0.2: w falls from 1 to 0 in 100 to 5 steps of delta_w,
# the paper's 0.05 in 20).
pressure.patience: {type: int, low: 10, high: 100, log: true}
pressure.delta: {type: float, low: 0.01, high: 0.2, step: 0.01}
