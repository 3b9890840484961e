"""`key`: how every schema field is declared (its default, check, meaning, identity, version)."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import field


def key(default, check, meaning: str, identity: bool = True, added: str | None = None):
    """A schema field. identity=False: it changes how a run is shown, never what it computes.
    added: the version that introduced it (optional in a config, identity only off its default)."""
    meta = {"check": check, "meaning": meaning, "identity": identity, "added": added}
    if isinstance(default, (list, dict)) or dataclasses.is_dataclass(default):
        return field(default_factory=lambda: copy.deepcopy(default), metadata=meta)
    return field(default=default, metadata=meta)
