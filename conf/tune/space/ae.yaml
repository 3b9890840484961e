# @package hydra.sweeper.space
# AE novelty: the authors' own grid of sparsity levels and layouts (Figs 3-4: 0.25, 0.5, 1.0 x
# [50], [100], [100,50]), and Adam's step around their 1e-3, a factor of 10 each way.
novelty.sparsity: {type: categorical, choices: [0.25, 0.5, 1.0]}
novelty.hidden: {type: categorical, choices: ["[50]", "[100]", "[100,50]"]}
novelty.lr: {type: float, low: 1e-4, high: 1e-2, log: true}
