"""`launcher=slurm`: hydra-submitit-launcher's SLURM launcher, with what a sweep on a cluster needs
of nsbench (slurm_launcher.py). A package under `hydra_plugins` so that Hydra finds it."""
