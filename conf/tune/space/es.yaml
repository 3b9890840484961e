# @package hydra.sweeper.space
# ES (every method steps by it): the paper's and the authors' alpha = 0.01 and sigma = 0.1 on every
# task, searched a factor of 5 each way, log-uniform (both act on the update multiplicatively).
es.lr: {type: float, low: 0.002, high: 0.05, log: true}
es.sigma: {type: float, low: 0.02, high: 0.5, log: true}
