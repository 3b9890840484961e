"""The config room: schema.py (every key, once), validate.py (walks it), checks.py (the one-line
errors), identity.py (a run's identity, and older configs read like new ones), store.py
(Hydra's ConfigStore side; imported only where Hydra composes)."""

from nsbench.config.checks import ConfigError
from nsbench.config.identity import complete, config_hash, upgrade
from nsbench.config.schema import PRESENTATION_KEYS
from nsbench.config.validate import validate

__all__ = ["ConfigError", "PRESENTATION_KEYS", "complete", "config_hash", "upgrade", "validate"]
