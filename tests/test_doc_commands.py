"""Every command in the README and the manual works as typed on a fresh clone, short of training:
each `python -m nsbench ...` is run with `--plan` (composed and validated as a run is, the sweep's
points counted, nothing trained), each `make ...` against make's own database (its target and
variables exist), each other `python -m nsbench.<module> <subcommand>` asks the module's --help for that
subcommand, each script named must exist. A code block's own set-up lines (mkdir, cp, a heredoc)
run before its commands, in a fresh folder whose conf/, Makefile and .venv are the clone's and whose
results/ is empty. A renamed key, group, target or subcommand in the code fails here.

The cluster and GPU commands are planned too: `--plan` needs neither a SLURM partition nor a
running Ray head nor a GPU (a placeholder address such as HEAD:6379 is only read, never dialled).
"""

import functools
import os
import re
import shlex
import subprocess
from pathlib import Path

import pytest

from tests.helpers import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs" / "manual").glob("*.md"))]
BLOCK = re.compile(r"^ *```[a-z]*\n(.*?)^ *```", re.S | re.M)
NSBENCH = re.compile(r"^(\.venv/bin/)?(python -m nsbench|nsbench)(\s|$)")
MODULE = re.compile(r"^(?:\.venv/bin/)?(?:python -m (nsbench\.[\w.]+)|(nsbench-analysis))(?:\s|$)")
SCRIPT = re.compile(r"^scripts/[\w.-]+\.(sh|py)(\s|$)")
SETUP = ("mkdir ", "cp ", "cat >")
# commands of an example whose files the page shows as a YAML block, not as commands that write them
EXAMPLE_ONLY = {"+sweep=my_sweep": "docs/manual/extending.md's sweeps/my_sweep.yaml, shown, not written"}


def _commands(page: Path) -> list[tuple[str, list[str], str]]:
    """(set-up script, the block's commands, where) for each code block holding a command."""
    out = []
    for n, block in enumerate(BLOCK.findall(page.read_text(encoding="utf-8"))):
        setup, commands, lines = [], [], iter(block.splitlines())
        for line in lines:
            line = line.strip().removeprefix("$ ")
            if line.startswith(SETUP):
                setup.append(line)
                if "<<'EOF'" in line:  # the heredoc's lines, to its end
                    for body in lines:
                        setup.append(body)
                        if body.strip() == "EOF":
                            break
            elif NSBENCH.match(line) or MODULE.match(line) or line.startswith(("make ", "python -m pytest")) or SCRIPT.match(line):
                commands.append(re.sub(r"\s+#\s.*$", "", line))  # the comment after it
        if commands:
            out.append(("\n".join(setup), commands, f"{page.relative_to(ROOT)} block {n + 1}"))
    return out


BLOCKS = [b for page in PAGES for b in _commands(page)]


@functools.cache
def _make_database() -> tuple[set[str], set[str]]:
    """The Makefile's targets and variables, as make itself reads them (-p prints its database;
    the target asked for does not exist, so no recipe runs: make -n would still run every recipe
    line that calls $(MAKE), a sweep's included)."""
    out = subprocess.run(["make", "-qp", "-f", "Makefile", "__no_such_target__"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120).stdout
    targets = {m.group(1) for m in re.finditer(r"^([\w.%/-]+):(?!=)", out, re.M)}
    variables = {m.group(1) for m in re.finditer(r"^(\w+) [:?+]?= ", out, re.M)}
    return targets, variables


def _fresh(tmp_path: Path) -> Path:
    """A folder that is the clone as far as the commands see: its code and configs, no results."""
    for name in ("conf", "nsbench", "hydra_plugins", "Makefile", "pyproject.toml", "setup.py", "docs",
                 "scripts", "tests", ".venv", "sweeps", "analysis"):
        if (ROOT / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "results").mkdir()
    return tmp_path


def _check(command: str, cwd: Path, env: dict) -> str | None:
    """None where the command works as typed (short of training), else what went wrong."""
    run = lambda args: subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)  # noqa: E731
    words = shlex.split(re.sub(r"<[^<>]+>", "PLACEHOLDER", command))  # results/runs/<a run>
    if command.startswith("make "):
        targets, variables = _make_database()
        unknown = [w for w in words[1:] if "=" not in w and w not in targets]
        unset = [w.split("=")[0] for w in words[1:] if "=" in w and w.split("=")[0] not in variables]
        # a file it reads must be there (FROM=docs/results/quick.parquet); results/... a run makes
        absent = [w for w in words[1:] if w.startswith("FROM=") and not (ROOT / w.split("=", 1)[1]).exists()]
        return f"make: no target {unknown}, no variable {unset}, no file {absent}" if unknown or unset or absent else None
    if command.startswith("python -m pytest"):
        missing = [w for w in words[3:] if not w.startswith("-") and not (ROOT / w.split("::")[0]).exists()]
        return f"no such test file: {missing}" if missing else None
    if command.startswith("scripts/"):
        return None if os.access(ROOT / words[0], os.X_OK) else f"{words[0]}: not an executable script"
    module = MODULE.match(command)
    if module:
        name = module.group(1) or "nsbench.analysis"
        sub = next((w for w in words[(1 if module.group(2) else 3):] if not w.startswith("-")), None)
        out = run([str(ROOT / ".venv" / "bin" / "python"), "-m", name, "--help"])
        if out.returncode != 0:
            return f"{name} --help: {out.stderr.strip()[-500:]}"
        return None if sub is None or sub in out.stdout else f"{name} has no subcommand {sub!r}"
    args = words[3:] if words[0].endswith("python") else words[1:]
    if not {"--help", "--cfg", "--plan"} & set(args):
        args.append("--plan")
    out = run([str(ROOT / ".venv" / "bin" / "python"), "-m", "nsbench", *args])
    said = out.stdout + out.stderr
    if out.returncode != 0:
        return f"exit {out.returncode}: {said.strip()[-800:]}"
    if "--plan" in args and "nothing was run" not in said:
        return f"--plan ran something? {said.strip()[-500:]}"
    return None


@pytest.mark.parametrize("setup,commands,where", BLOCKS, ids=[b[2] for b in BLOCKS])
def test_every_command_of_the_readme_and_the_manual_works_as_typed(setup, commands, where, tmp_path):
    cwd = _fresh(tmp_path)
    env = {**os.environ, "PATH": f"{ROOT / '.venv' / 'bin'}{os.pathsep}{os.environ['PATH']}"}  # activated
    if setup:
        done = subprocess.run(["bash", "-ec", setup], cwd=cwd, env=env, capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, f"{where}: set-up failed: {done.stderr}"
    wrong = {}
    for command in commands:
        if any(key in command for key in EXAMPLE_ONLY):
            continue
        problem = _check(command, cwd, env)
        if problem:
            wrong[command] = problem
    assert not wrong, f"{where}: " + "\n".join(f"{c}\n    {p}" for c, p in wrong.items())


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_a_page_whose_commands_need_the_environment_says_how_to_activate_it(page):
    """`python -m nsbench` fails on a fresh clone (No module named nsbench) unless .venv is active:
    a page that types bare `python` or `nsbench` says so (the README types .venv/bin/python), but
    for a block that installs nsbench itself first (pip install: a cluster's own environment)."""
    bare = [line for block in BLOCK.findall(page.read_text(encoding="utf-8")) if "pip install" not in block
            for line in block.splitlines() if re.match(r"(python -m|nsbench)\b", line.strip())]
    assert not bare or "source .venv/bin/activate" in page.read_text(encoding="utf-8"), bare[:3]


def test_the_commands_found_cover_every_page_that_has_commands():
    """The extraction finds the README's quick start and the manual's pages with commands (a
    change of fence style would otherwise leave them untested)."""
    pages = {where.split(" block")[0] for _, _, where in BLOCKS}
    assert {"README.md", "docs/manual/running.md", "docs/manual/sweeps.md", "docs/manual/figures.md"} <= pages
    readme = [c for _, cs, where in BLOCKS if where.startswith("README") for c in cs]
    assert ".venv/bin/python -m nsbench env=hopper method=ns_knn seed=3" in readme and "make run" in readme
