"""The config room: schema.py (every key, once), validate.py (walks it), checks.py (the one-line
errors), store.py (Hydra's ConfigStore side; imported only where Hydra composes)."""

from nsbench.config.checks import ConfigError
from nsbench.config.schema import PRESENTATION_KEYS, config_hash
from nsbench.config.validate import validate

__all__ = ["ConfigError", "PRESENTATION_KEYS", "config_hash", "validate"]
