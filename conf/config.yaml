# nsbench: the root config. Every key's default, allowed values and meaning are declared once, in
# nsbench/config/schema.py (`python -m nsbench --cfg job` prints the composed config).
# Groups: env, method (composed of novelty: knn | ae and pressure: reward | novelty | adaptive),
# variant (paper | authors), budget, rerun (off | save | spawn | connect | serve), tracker (a list of
# tensorboard | mlflow | wandb), launcher (basic | local | slurm | submitit_local | ray); +sweep=NAME picks a sweep from the top-level sweeps/ folder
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
  - tracker: []               # experiment trackers beside metrics.csv: tracker=[tensorboard,mlflow,wandb]
  - launcher: basic
  - override hydra/job_logging: nsbench

hydra:
  callbacks:
    folder_check:
      _target_: nsbench.launch.folders.FolderCheck
    sweep_summary:
      _target_: nsbench.launch.sweep_summary.SweepSummary
    sweep_progress:
      _target_: nsbench.launch.sweep_summary.SweepProgress
  run:
    dir: results/runs/${now:%Y-%m-%d_%H-%M-%S}_${env.name}_${method.name}_seed${seed}
  sweep:
    dir: results/sweeps/manual/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.override_dirname}
  job:
    chdir: false
  help:  # python -m nsbench --help (Hydra fills in $APP_CONFIG_GROUPS: one line per group, its options)
    app_name: nsbench
    template: |-
      nsbench: novelty-guided evolution strategies on MuJoCo, reproducing and testing "Novelty-Guided
      Reinforcement Learning via Encoded Behaviors" (IJCNN 2020).

      Usage: python -m nsbench [group=option ...] [key=value ...] [+sweep=NAME]

        python -m nsbench                                   the default job: NSR-AE on HalfCheetah, budget=quick
        python -m nsbench env=hopper method=ns_knn seed=3   another task, method and seed
        python -m nsbench +sweep=sparsity budget=smoke      a multi-seed sweep (here tiny, in seconds)
        python -m nsbench +sweep=methods --plan             what a sweep will cost (its points, steps, time); runs nothing
        python -m nsbench --cfg job                         print the composed config instead of running

      == Config groups (group=option) ==
      $APP_CONFIG_GROUPS
      env: the task; method: the novelty kind and reward pressure (it sets novelty and pressure);
      budget: generations, population and the sweeps' seeds; variant=authors: the authors' code (it
      sets variant_novelty and variant_task); rerun: the recording; launcher: where a sweep's runs
      go; sweep: a grid of runs (+sweep=NAME); protocol: a study's declaration, which the report judges
      its claims by (conf/protocol, analysis/protocol.py), not a run option.

      Every key with its default, allowed values and meaning: docs/manual/config.md.
      The manual: README.md and docs/ (make docs renders it as a site in results/site).
      Hydra's own flags: --hydra-help
