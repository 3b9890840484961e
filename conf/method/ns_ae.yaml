# @package _global_
# Pure novelty: w = 0 fixed.
method:
  name: ns_ae
novelty:
  kind: ae
  hidden: [100]            # encoder layers; the code layer is the last
  sparsity: 0.25           # fraction of code units kept per sample, in (0, 1]
  archive_size: 1000       # FIFO behaviour buffer the AE trains on
  batch_size: 100
  lr: 0.001
  steps_per_generation: 5  # Adam minibatch steps per generation
  epochs_per_generation: null  # set: passes over the buffer instead (the authors' runs: 1 or 5)
  reset_optimizer: false   # true: a fresh Adam each generation (the authors' code)
pressure:
  initial: 0.0
  adapt: false
  delta: 0.05
  patience: 50
