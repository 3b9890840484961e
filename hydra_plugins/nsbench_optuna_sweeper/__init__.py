"""`hydra/sweeper=nsbench_optuna`: nsbench's Hydra sweeper that tunes a method with Optuna's
ask/tell API, the study kept in SQLite in the sweep folder so that a relaunch continues it."""
