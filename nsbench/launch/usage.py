"""`python -m nsbench --help` without Hydra's listing of the config groups, which deep-copies the
whole config repository once per group and option (about 140 copies: 2 of the 2.2 s that --help
took). The text is the one Hydra prints: conf/config.yaml's help template with $APP_CONFIG_GROUPS
filled in from conf/ and from the groups the schema registers in Hydra's ConfigStore
(tests/test_docs.py compares the two, character for character)."""

from __future__ import annotations

import os
import string
from pathlib import Path

CONFIG_FLAGS = ("--config-dir", "-cd", "--config-path", "-cp", "--config-name", "-cn")  # Hydra's, not ours


def config_flags(argv) -> tuple[list[str], str | None, str | None]:
    """(the other arguments, the folder of Hydra's --config-dir / -cd (a separate argument or =),
    the first flag that changes Hydra's primary config (--config-path/-cp/--config-name/-cn) or None)."""
    rest, folder, primary, it = [], None, None, iter(argv)
    for a in it:
        flag, eq, value = a.partition("=")
        if flag in ("--config-dir", "-cd"):
            folder = value if eq else next(it, None)
        elif flag in CONFIG_FLAGS:
            primary = primary or flag
            if not eq:
                next(it, None)
        else:
            rest.append(a)
    return rest, folder, primary


def own_config_folder(argv) -> str | None:
    """The config flag a command line gives Hydra (its groups are then not only conf/'s), or None."""
    return next((a for a in argv if a.split("=", 1)[0] in CONFIG_FLAGS), None)


def _hydras(group: str) -> bool:
    return group == "hydra" or group.startswith("hydra/")


def config_groups(conf_dir: Path) -> dict[str, set[str]]:
    """{group: its options} of a config folder and of the ConfigStore, Hydra's own groups left out."""
    from hydra.core.config_store import ConfigStore

    import nsbench.config.store  # noqa: F401  (registers the schema's groups)

    found: dict[str, set[str]] = {}
    for folder, _, files in os.walk(conf_dir, followlinks=True):  # conf/sweep links to sweeps/
        group = Path(folder).relative_to(conf_dir).as_posix()
        options = {Path(f).stem for f in files if f.endswith(".yaml")}
        if group != "." and not _hydras(group) and options:
            found.setdefault(group, set()).update(options)

    def walk(node: dict, prefix: str) -> None:
        for name, child in node.items():
            if isinstance(child, dict):
                walk(child, f"{prefix}{name}/")
            elif prefix and not _hydras(prefix[:-1]):
                found.setdefault(prefix[:-1], set()).add(name.removesuffix(".yaml"))

    walk(ConfigStore.instance().repo, "")
    return found


def help_text(conf_dir: Path) -> str | None:
    """The help Hydra would print, or None where the template asks for more than the groups (then
    Hydra renders it)."""
    import yaml

    template = yaml.safe_load((conf_dir / "config.yaml").read_text())["hydra"]["help"]["template"]
    groups = config_groups(conf_dir)
    listing = "".join(f"{g}: {', '.join(sorted(groups[g]))}\n" for g in sorted(groups))
    try:
        return string.Template(template).substitute(APP_CONFIG_GROUPS=listing)
    except (KeyError, ValueError):
        return None


def print_help() -> bool:
    """Print the help; False where Hydra must render it."""
    from nsbench.config.store import CONF_DIR

    text = help_text(CONF_DIR)
    if text is not None:
        print(text)
    return text is not None
