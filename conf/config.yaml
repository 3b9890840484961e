# nsbench: the root config. Every key's default, allowed values and meaning are declared once, in
# nsbench/config/schema.py (`python -m nsbench --cfg job` prints the composed config).
# Groups: env, method (composed of novelty: knn | ae and pressure: reward | novelty | adaptive),
# variant (paper | authors), budget, rerun (off | save | spawn | connect | serve), launcher (basic | local | slurm |
# submitit_local | ray); +sweep=NAME picks a sweep from the top-level sweeps/ folder
# (conf/sweep links to it).
defaults:
  - nsbench_defaults
  - _self_
  - env: half_cheetah         # the default job: a quick HalfCheetah run visibly learns in about 2 min
  - method: nsr_ae
  - variant: paper            # paper (the text) | authors (the reference code, defects included)
  - optional variant_task: ${variant}_${env}
  - budget: quick
  - rerun: save
  - launcher: basic
  - override hydra/job_logging: nsbench

hydra:
  callbacks:
    folder_check:
      _target_: nsbench.folders.FolderCheck
    sweep_summary:
      _target_: nsbench.sweep_summary.SweepSummary
    sweep_progress:
      _target_: nsbench.sweep_summary.SweepProgress
  run:
    dir: results/runs/${now:%Y-%m-%d_%H-%M-%S}_${env.name}_${method.name}_seed${seed}
  sweep:
    dir: results/sweeps/manual/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.override_dirname}
  job:
    chdir: false
