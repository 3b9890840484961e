"""Layer 4: the ES loop as the paper states it (es, optim, shaping, normalizer, pressure, trainer).
It never imports envs/: the evaluation is a callable handed in (run/build.py)."""
