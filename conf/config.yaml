# nsbench: the root config. Groups: env, method, budget, rerun, launcher (basic | local | slurm |
# submitit_local | ray); +sweep=NAME picks a
# sweep from the top-level sweeps/ folder (conf/sweep links to it).
defaults:
  - _self_
  - env: inverted_pendulum
  - method: nsr_ae
  - budget: quick
  - rerun: save
  - launcher: basic
  - override hydra/job_logging: nsbench

seed: 0
generations: ???        # set by the budget
quiet: false            # true: no progress lines
plot: true              # write learning_curve.png into the run folder at the end
progress_every: 10      # a progress line every N generations
workers: auto           # evaluation processes: auto = every CPU this process may use (identical results for any count)
backend: auto           # auto (fast MuJoCo backend where supported, else gymnasium) | mujoco | gym
checkpoint_every: 10    # generations between checkpoints (0: never)

behavior:
  length: 50            # L: points sampled over the episode

policy:
  hidden: [64, 64]
  stochastic: false     # true: Gaussian head with softplus std (the authors' runs)

es:
  population: 50
  sigma: 0.1
  lr: 0.01
  mirrored: true
  optimizer: sgd        # sgd | adam
  weight_decay: 0.0
  obs_norm: false
  layerwise: false      # true: perturb and update one random layer per generation (authors' ES)

hydra:
  callbacks:
    sweep_summary:
      _target_: nsbench.sweep_summary.SweepSummary
  run:
    dir: results/runs/${now:%Y-%m-%d_%H-%M-%S}_${env.name}_${method.name}_seed${seed}
  sweep:
    dir: results/sweeps/manual/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [sweep, budget, launcher, rerun, quiet, workers, hydra.launcher.n_jobs]
