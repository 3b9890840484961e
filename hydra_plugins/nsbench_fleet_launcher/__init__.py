"""`launcher=fleet`: nsbench's Hydra launcher that steps a sweep's runs of one task together
(nsbench/run/fleet.py). A package under `hydra_plugins` so that Hydra finds it."""
