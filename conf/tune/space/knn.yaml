# @package hydra.sweeper.space
# kNN novelty: k around the paper's 10 (the authors' only value); the archive from 10 generations
# of n = 50 to 40 (the paper's 1000 is 20), log-uniform.
novelty.k: {type: int, low: 3, high: 30, log: true}
novelty.archive_size: {type: int, low: 500, high: 2000, log: true}
