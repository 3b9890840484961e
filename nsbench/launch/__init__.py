"""Layer 9: what a user types, before and around Hydra's launch: the CLI adapter, --help, --plan,
the relaunch checks, the sweep summary and progress, tuning and replay."""
