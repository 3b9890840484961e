"""A misspelt key on the command line (`es.sigm=0.1`) named with the keys it may have meant,
before Hydra composes anything. Hydra's own answer ("To append to your config use +es.sigm=0.1")
pointed to a key that nsbench's validation then refuses."""

from __future__ import annotations

import dataclasses
import difflib
import functools

from nsbench.launch.usage import CONFIG_FLAGS

CHECKED_ELSEWHERE = ("hydra", "tracker")  # Hydra's own keys; the trackers' sinks (config/validate.py)


def known_keys() -> dict[str, list[str]]:
    """{section: its keys}; "" the root's plain keys and config groups. A novelty section's keys are
    those of every novelty kind (which apply depends on the method)."""
    from nsbench.config import schema
    from nsbench.config.novelty import NOVELTY_KINDS

    names = lambda section: [f.name for f in dataclasses.fields(section)]  # noqa: E731
    groups = list(options_of())
    keys = {"": sorted({*names(schema.Run), *groups}), "novelty": sorted({n for k in NOVELTY_KINDS.values() for n in names(k)})}
    keys.update({name: names(section) for name, section in schema.SECTIONS.items()})
    return keys


@functools.cache
def options_of() -> dict[str, list[str]]:
    """{config group: its options}: conf/'s and the ConfigStore's (rerun=, pressure=)."""
    from nsbench.config.store import CONF_DIR
    from nsbench.launch.usage import config_groups

    return {group: sorted(options) for group, options in config_groups(CONF_DIR).items()
            if "/" not in group and group not in CHECKED_ELSEWHERE}


def suggestion(name: str, names: list[str], prefix: str = "") -> str:
    """"did you mean X or Y?" for the nearest names, or where the keys are listed."""
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    if close:
        return "did you mean " + " or ".join(prefix + c for c in close) + "?"
    return "the keys: docs/manual/config.md"


def misspelt(argv) -> str | None:
    """One line for the first override whose key no section has, or None. Not checked: `+`, `~`
    and `++` overrides (validation names an added key), flags, and command lines with a config
    folder of the user's own (its groups are not conf/'s). A group's option is checked too
    (`env=hopperr`: did you mean env=hopper?)."""
    if any(a.split("=", 1)[0] in CONFIG_FLAGS for a in argv):
        return None
    keys = None
    for arg in argv:
        key, sep, value = arg.partition("=")
        if not sep or arg.startswith(("-", "+", "~")) or "@" in key or key.split(".")[0] in CHECKED_ELSEWHERE:
            continue
        keys = keys or known_keys()
        head, _, rest = key.partition(".")
        if head in keys and head and rest:  # a section's key
            name = rest.split(".")[0]
            if name in keys[head]:
                continue
            return f"{key}={value}: not a key of {head}; {suggestion(name, keys[head], head + '.')}"
        if not rest and head in options_of():
            wrong = [v for v in value.split(",") if v not in options_of()[head]]
            if wrong and not any(c in value for c in "()[]{}$:"):  # not a sweep function or an interpolation
                return (f"{key}={value}: {wrong[0]} is not an option of {head} (options: "
                        f"{', '.join(options_of()[head])}); {suggestion(wrong[0], options_of()[head], head + '=')}")
            continue
        if head in keys[""]:
            continue  # a plain key, or a section's own option
        return f"{key}={value}: not a key of the config; {suggestion(head, keys[''])}"
    return None
