"""The house rules of docs/ARCHITECTURE.md, checked: rooms import only downward (or within their
own floor), and no module grows past ~300 lines."""

import ast
from pathlib import Path

import pytest

from tests.helpers import ROOT

# Floors, lowest first. A module may import modules of its own floor or below, never above.
FLOORS = [
    ["nsbench", "nsbench.seeding", "nsbench.records", "nsbench.atomic", "nsbench.metrics", "nsbench.optim",
     "nsbench.shaping", "nsbench.normalizer", "nsbench.pressure", "nsbench.policy", "nsbench.viz", "nsbench.lock",
     "nsbench.stopping", "nsbench.run_paths", "nsbench.provenance", "nsbench.final", "nsbench.integrity"],
    ["nsbench.es", "nsbench.novelty", "nsbench.envs.behaviors", "nsbench.envs.tasks"],
    ["nsbench.envs"],  # the backends and the evaluators
    ["nsbench.trainer", "nsbench.results", "nsbench.checkpoint", "nsbench.behavior_log", "nsbench.progress",
     "nsbench.viz.curve",
     "nsbench.viz.rerun_recorder", "nsbench.viz.bodies", "nsbench.viz.plots", "nsbench.config", "nsbench.bundle",
     "nsbench.packing", "nsbench.unpacking", "nsbench.studies", "nsbench.sweep_grid"],
    ["nsbench.build", "nsbench.trackers"],  # trackers: sinks the runner adds as callbacks
    ["nsbench.runner", "nsbench.fleet"],  # one run in one folder; many runs of one task stepped together
    ["nsbench.cli", "nsbench.__main__", "nsbench.usage", "nsbench.sweep_summary", "nsbench.plan", "nsbench.folders", "nsbench.bench",
     "nsbench.tuning", "nsbench.relaunch", "nsbench.replay"],
    ["nsbench.analysis"],
]


def floor_of(module: str) -> int:
    """The floor of the longest prefix that names the module."""
    best, level = -1, None
    for i, names in enumerate(FLOORS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, level = len(name), i
    assert level is not None, f"{module} is on no floor of tests/test_architecture.py"
    return level


def modules():
    """(module name, file): analysis/ is installed as nsbench.analysis (pyproject's package-dir)."""
    for folder, package in (("nsbench", "nsbench"), ("analysis", "nsbench.analysis")):
        for path in sorted((ROOT / folder).rglob("*.py")):
            parts = path.relative_to(ROOT / folder).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            yield ".".join((package, *parts)), path


def imports(path: Path, module: str):
    """Every nsbench/analysis module a file imports, at its top or inside a function."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            names = [base]
        else:
            continue
        yield from (n for n in names if n.split(".")[0] == "nsbench")


@pytest.mark.parametrize("module,path", list(modules()), ids=lambda x: str(x).rsplit("/", 1)[-1])
def test_rooms_import_only_downward(module, path):
    here = floor_of(module)
    upward = [m for m in imports(path, module) if floor_of(m) > here]
    assert not upward, f"{module} (floor {here}) imports from above: {upward}"


@pytest.mark.parametrize("module,path", list(modules()), ids=lambda x: str(x).rsplit("/", 1)[-1])
def test_no_module_over_300_lines(module, path):
    assert len(path.read_text().splitlines()) <= 300, module


def top_level_imports(path: Path, module: str, known: set[str]):
    """The nsbench modules a file imports when it is loaded (its body, not its functions);
    `from x import y` counts as x.y where that is a module."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.split(".")[0] == "nsbench")
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            if base.split(".")[0] == "nsbench":
                subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in known]
                yield from subs or [base]


def test_no_import_cycle_at_load_time():
    """A cycle of top-level imports breaks on whichever module is imported first (envs/ once had
    backends -> vec_mjx -> evaluator -> backends); imports inside functions are how to break one."""
    found = dict(modules())
    graph = {m: {n for n in top_level_imports(p, m, set(found)) if n in found and n != m} for m, p in found.items()}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = "open"
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack + [n])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, " | ".join(" -> ".join(c) for c in cycles)
