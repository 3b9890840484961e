"""A misspelt key on the command line (`es.sigm=0.1`) named with the keys it may have meant,
before Hydra composes anything. Hydra's own answer ("To append to your config use +es.sigm=0.1")
pointed to a key that nsbench's validation then refuses."""

from __future__ import annotations

import dataclasses
import difflib
import functools

from nsbench.launch.usage import config_flags

CHECKED_ELSEWHERE = ("hydra", "tracker")  # Hydra's own keys; the trackers' sinks (config/validate.py)


def known_keys(folder: str | None = None) -> dict[str, list[str]]:
    """{section: its keys}; "" the root's plain keys and config groups. A novelty section's keys are
    those of every novelty kind (which apply depends on the method)."""
    from nsbench.config import schema
    from nsbench.config.novelty import NOVELTY_KINDS

    names = lambda section: [f.name for f in dataclasses.fields(section)]  # noqa: E731
    groups = list(options_of(folder))
    keys = {"": sorted({*names(schema.Run), *groups}), "novelty": sorted({n for k in NOVELTY_KINDS.values() for n in names(k)})}
    keys.update({name: names(section) for name, section in schema.SECTIONS.items()})
    return keys


@functools.cache
def options_of(folder: str | None = None) -> dict[str, list[str]]:
    """{config group: its options}: conf/'s, the ConfigStore's (rerun=, pressure=) and those of a
    config folder of the user's own (--config-dir: its methods and tasks are options too)."""
    from pathlib import Path

    from nsbench.config.store import CONF_DIR
    from nsbench.launch.usage import config_groups

    found: dict[str, set[str]] = {}
    for conf in [CONF_DIR] + ([Path(folder)] if folder and Path(folder).is_dir() else []):
        for group, options in config_groups(conf).items():
            found.setdefault(group, set()).update(options)
    return {group: sorted(options) for group, options in found.items()
            if "/" not in group and group not in CHECKED_ELSEWHERE}


def suggestion(name: str, names: list[str], prefix: str = "") -> str:
    """"did you mean X or Y?" for the nearest names, or where the keys are listed."""
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    if close:
        return "did you mean " + " or ".join(prefix + c for c in close) + "?"
    return "the keys: docs/manual/config.md"


def misspelt(argv) -> str | None:
    """One line for the first override whose key no section has, or None. Not checked: `+`, `~`
    and `++` overrides (validation names an added key), flags, and command lines that change Hydra's
    primary config (--config-path, --config-name). With --config-dir, the folder's groups and options
    count beside conf/'s. A group's option is checked too (`env=hopperr`: did you mean env=hopper?)."""
    _, folder, other_primary = config_flags(argv)
    if other_primary:
        return None
    keys = None
    for arg in argv:
        key, sep, value = arg.partition("=")
        if not sep or arg.startswith(("-", "+", "~")) or "@" in key or key.split(".")[0] in CHECKED_ELSEWHERE:
            continue
        keys = keys or known_keys(folder)
        head, _, rest = key.partition(".")
        if head in keys and head and rest:  # a section's key
            name = rest.split(".")[0]
            if name in keys[head]:
                continue
            return f"{key}={value}: not a key of {head}; {suggestion(name, keys[head], head + '.')}"
        options = options_of(folder)
        if not rest and head in options:
            wrong = [v for v in value.split(",") if v not in options[head]]
            if wrong and not any(c in value for c in "()[]{}$:"):  # not a sweep function or an interpolation
                return (f"{key}={value}: {wrong[0]} is not an option of {head} (options: "
                        f"{', '.join(options[head])}); {suggestion(wrong[0], options[head], head + '=')}")
            continue
        if head in keys[""]:
            continue  # a plain key, or a section's own option
        return f"{key}={value}: not a key of the config; {suggestion(head, keys[''])}"
    return None
