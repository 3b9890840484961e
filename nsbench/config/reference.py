"""The config reference page, generated from the schema: every key with its default, allowed
values, meaning and whether it is part of a run's identity.

    python -m nsbench.config.reference > docs/manual/config.md     (make config-reference does it)

tests/test_docs.py checks that the committed page is what this gives and names any schema key
the page lacks, so a key added to schema.py without regenerating the page fails the tests.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from nsbench.config import checks, schema
from nsbench.config.store import method_options

PAGE = Path("docs") / "manual" / "config.md"  # relative to the repository root

# Where a group's options live (conf/<group>/*.yaml), or the schema's own options.
GROUP_FILES = ("env", "method", "budget", "variant")


def allowed(check) -> str:
    """A check as the values it allows, in words."""
    if check is None:
        return ""
    if isinstance(check, checks.Optional):
        return f"{allowed(check.check)}, or `null`"
    if isinstance(check, checks.Choice):
        return ", ".join(f"`{c}`" for c in check.choices)
    if isinstance(check, checks.AutoOrInt):
        return f"`auto` or an integer ≥ {check.lo}"
    if isinstance(check, checks.Int):
        if check.allowed:
            return _words(check.allowed).split(" (")[0]
        if check.lo is not None and check.hi is not None:
            return f"an integer in [{check.lo}, {check.hi}]"
        return f"an integer ≥ {check.lo}" if check.lo is not None else "an integer"
    if isinstance(check, checks.Num):
        if check.lo is None:
            return "a number"
        left = "(" if check.lo_open else "["
        if check.hi is not None:
            return f"a number in {left}{check.lo}, {check.hi}]"
        return f"a number {'>' if check.lo_open else '≥'} {check.lo}"
    if isinstance(check, checks.IsA):
        return _words(check.allowed)
    if isinstance(check, checks.Layers):
        return "a non-empty list of positive integers, e.g. `[100]` or `[100,50]`"
    if isinstance(check, checks.Subset):
        return "a comma-separated list of " + ", ".join(f"`{c}`" for c in check.choices)
    if isinstance(check, checks.Anything):
        return "anything (read by the sweeps)"
    if isinstance(check, checks.GymId):
        return "a registered gymnasium id, e.g. `Hopper-v5`"
    return type(check).__name__  # a check this page does not know yet: its name


def _words(text: str) -> str:
    text = text.removeprefix("must be ").replace(">=", "≥")
    return text.replace("{}", "`{}`").replace("{name: value}", "`{name: value}`")


def _value(v) -> str:
    if v == schema.MISSING:
        return "(set by the group)"
    if v is None:
        return "`null`"
    if isinstance(v, bool):
        return f"`{str(v).lower()}`"
    if isinstance(v, (list, dict)):
        return f"`{json.dumps(v)}`"
    return f"`{v}`"


def _identity(f, section) -> str:
    """section: the root field that holds f's section (None for the root's own keys)."""
    if not f.metadata["identity"] or (section is not None and not section.metadata["identity"]):
        return "no"
    added = f.metadata["added"] or (section.metadata["added"] if section is not None else None)
    return f"when not at its default (added in {added})" if added else "yes"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("<", "&lt;")


def _table(rows) -> list[str]:
    out = ["| key | default | allowed | identity | meaning |", "|---|---|---|---|---|"]
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return out


def _rows(section, prefix: str, holder) -> list[tuple]:
    return [(f"`{prefix}{f.name}`", _value(schema.default_of(f)), allowed(f.metadata["check"]),
             _identity(f, holder), f.metadata["meaning"])
            for f in dataclasses.fields(section) if holder is not None or f.metadata["check"] is not None]


def sections() -> list[tuple[str, str, type, object]]:
    """(heading, key prefix, dataclass, the root field holding it) for every section of the page, in
    order; the root's plain keys first (prefix '', holder None)."""
    out = [("Top-level keys", "", schema.Run, None)]
    for f in dataclasses.fields(schema.Run):
        if f.metadata["check"] is not None:
            continue
        if f.name == "novelty":
            for kind, section in schema.NOVELTY_KINDS.items():
                out.append((f"novelty={kind}", "novelty.", section, f))
        elif f.name == "tracker":
            for name, section in schema.TRACKERS.items():
                out.append((f"tracker={name}", f"tracker.{name}.", section, f))
        elif f.name in schema.SECTIONS:
            out.append((f.name, f"{f.name}.", schema.SECTIONS[f.name], f))
    return out


def schema_keys() -> list[tuple[str, str]]:
    """(heading, dotted key) for every key the page must hold."""
    keys = []
    for heading, prefix, section, _ in sections():
        for f in dataclasses.fields(section):
            if prefix or f.metadata["check"] is not None:
                keys.append((heading, f"{prefix}{f.name}"))
    return keys


def _intro(name: str, meaning: str) -> list[str]:
    lines = [f"{meaning[0].upper()}{meaning[1:]}."]
    if name in GROUP_FILES:
        lines.append(f"Group `{name}=`: its options are the files in `conf/{name}/` (`python -m nsbench --help` "
                     "lists them); a key marked *(set by the group)* is one every option's file sets.")
    if name == "pressure":
        rules = "; ".join(f"`pressure={rule}`: initial {p.initial}, adapt {str(p.adapt).lower()}"
                          for rule, p in schema.PRESSURE_RULES.items())
        lines.append(f"Set by the method, from one of three rules: {rules}.")
    if name == "rerun":
        lines.append(f"Group `rerun=`: one of {', '.join(f'`{m}`' for m in schema.RERUN_MODES)} "
                     "(each sets `rerun.mode`); the whole section is presentation, never identity.")
    return lines


def render() -> str:
    lines = [
        "# Config reference",
        "",
        "<!-- Generated by `python -m nsbench.config.reference` from nsbench/config/schema.py: do not edit. -->",
        "",
        "Every key of a run's config, as `nsbench/config/schema.py` declares it. Set any of them on the command",
        "line (`python -m nsbench es.sigma=0.05`); `python -m nsbench --cfg job` prints the composed config.",
        "A bad value fails before any work with one line naming the key, the value and what is allowed.",
        "",
        "**identity**: whether the key is part of a run's identity (its config hash, which decides whether a",
        "run is already complete and which checkpoint it resumes). *no*: it changes how a run is shown,",
        "never what it computes. *when not at its default*: a key added after the first release; runs that",
        "leave it at its default keep the identity they had before it existed.",
        "",
        "This page is generated: `python -m nsbench.config.reference > docs/manual/config.md` (or `make config-reference`).",
        "",
    ]
    lines += _catalogue() + [""]
    meanings = {f.name: f.metadata["meaning"] for f in dataclasses.fields(schema.Run)}
    for heading, prefix, section, holder in sections():
        lines += [f"## {heading}", ""]
        if holder is None:
            lines += ["The sections below (`behavior`, `es`, ...) hold the other keys.", ""]
        else:
            meaning = meanings[holder.name]
            if heading.startswith("tracker="):
                name = heading.split("=")[1]
                meaning = (f"the {name} tracker, when `tracker=` lists it (e.g. `tracker=[{name}]`; several: "
                           "`tracker=[tensorboard,mlflow,wandb]`); presentation, never identity; see "
                           "[Experiment trackers](trackers.md)")
            elif heading.startswith("novelty="):
                kind = heading.split("=")[1]
                methods = ", ".join(f"`{m}`" for m, k in method_options().items() if k == kind)
                meaning = f"the novelty scorer of {methods} (set by the method)"
            lines += _intro(holder.name, meaning) + [""]
        lines += _table(_rows(section, prefix, holder)) + [""]
    return "\n".join(lines)


def _catalogue() -> list[str]:
    """The tasks and methods the configs define (conf/env/, conf/method/), as composed."""
    import yaml

    from nsbench.config.store import CONF_DIR, compose_config

    lines = ["## The tasks and methods in conf/", "", "| `env=` | gymnasium id | BC | horizon | paper_generations |",
             "|---|---|---|---|---|"]
    for p in sorted((CONF_DIR / "env").glob("*.yaml")):
        e = yaml.safe_load(p.read_text())
        lines.append(f"| `{p.stem}` | `{e['gym_id']}` | `{e['bc']}` | {e['max_episode_steps']} | "
                     f"{e.get('paper_generations') or '-'} |")
    lines += ["", "| `method=` | novelty | reward pressure w |", "|---|---|---|"]
    for name, kind in method_options().items():
        pr = compose_config([f"method={name}"])["pressure"]
        rule = f"from {pr['initial']:g}, adapted" if pr["adapt"] else f"{pr['initial']:g} fixed"
        lines.append(f"| `{name}` | {kind or '-'} | {rule} |")
    return lines


if __name__ == "__main__":
    print(render(), end="")
