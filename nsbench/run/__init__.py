"""Layer 7: one run in one folder (build, runner, checkpoints, the run record, locks, signals),
many runs of a task stepped together (fleet), and the trackers. torch enters for checkpoints."""
