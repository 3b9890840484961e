"""The house rules of docs/ARCHITECTURE.md, checked on every import (at a module's top or inside a
function): packages in layers that import only downward, never a sibling of their layer, no
import cycle, analysis apart from the run and launch machinery, and no module past ~300 lines."""

import ast
from pathlib import Path

import pytest

from tests.helpers import ROOT

# Layers, lowest first. A package imports its own modules and the packages of lower layers only.
LAYERS = [
    ["nsbench.core"],                                      # numpy and the standard library
    ["nsbench"],                                           # the package's __init__: the kernel policy, first
    ["nsbench.envs", "nsbench.novelty", "nsbench.viz"],    # MuJoCo/JAX; torch for the AEs; rerun
    ["nsbench.method"],                                    # the ES loop: never envs
    ["nsbench.config"],                                    # Hydra starts here
    ["nsbench.results"],                                   # pandas, Parquet
    ["nsbench.run", "nsbench.analysis"],                   # one run in one folder; the figures and report
    ["nsbench.bench", "hydra_plugins"],                    # beside the package: launcher=fleet and slurm, the optuna sweeper
    ["nsbench.launch"],
    ["nsbench.__main__"],
]
FLAT = {"nsbench", "nsbench.__main__"}  # the modules left in nsbench/ itself (at most three)


def package_of(module: str) -> str:
    """The package of the longest layer entry that names the module ("nsbench" itself: its __init__;
    hydra_plugins: its plugins, one package)."""
    best = max((name for layer in LAYERS for name in layer
                if module == name or (name != "nsbench" and module.startswith(name + "."))), key=len, default=None)
    assert best is not None, f"{module} is in no layer of tests/test_architecture.py"
    return best


def layer_of(module: str) -> int:
    package = package_of(module)
    return next(i for i, layer in enumerate(LAYERS) if package in layer)


def modules() -> dict[str, Path]:
    """{module name: file}: analysis/ is installed as nsbench.analysis (pyproject's package-dir)."""
    found = {}
    for folder, package in (("nsbench", "nsbench"), ("analysis", "nsbench.analysis"), ("hydra_plugins", "hydra_plugins")):
        for path in sorted((ROOT / folder).rglob("*.py")):
            parts = path.relative_to(ROOT / folder).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            found[".".join((package, *parts))] = path
    return found


MODULES = modules()


def imports(module: str, path: Path) -> set[str]:
    """The nsbench modules a file imports, anywhere in it: `from a import b` counts as a.b where
    that is a module, else as a (the package's own __init__); importlib.import_module("a.b") with
    a literal name counts too."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if base.split(".")[0] == "analysis":  # the clone's name for nsbench.analysis (below)
                base = f"nsbench.{base}"
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            subs = {f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in MODULES}
            out |= subs or {base}
        elif (isinstance(node, ast.Call) and node.args
              and getattr(node.func, "attr", getattr(node.func, "id", "")) in ("import_module", "__import__")):
            name = named(node.args[0])
            if name:
                out.add(name)
    # the clone's top-level analysis/ is nsbench.analysis once installed: imported by that name or not at all
    out = {f"nsbench.{n}" if n.split(".")[0] == "analysis" else n for n in out}
    return {n for n in out if n.split(".")[0] in ("nsbench", "hydra_plugins") and n != module}


def named(arg) -> str | None:
    """The module an import_module/__import__ argument names: a string, or an f-string's literal start
    up to its first field ("nsbench.analysis.{name}": a module of nsbench.analysis, counted as that
    package); None where nothing of it is literal (a sink chosen from a table of names)."""
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return arg.value
    if isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
        return arg.values[0].value.rstrip(".") or None
    return None


GRAPH = {m: {n for n in imports(m, p) if n in MODULES} for m, p in MODULES.items()}
IDS = dict(ids=lambda x: str(x).rsplit("/", 1)[-1])


@pytest.mark.parametrize("module", sorted(MODULES))
def test_packages_import_only_their_own_modules_and_lower_layers(module):
    here, package = layer_of(module), package_of(module)
    wrong = sorted(n for n in GRAPH[module] if package_of(n) != package and layer_of(n) >= here)
    assert not wrong, f"{module} (layer {here + 1}, {package}) imports its own layer's or a higher one's: {wrong}"


def test_every_import_of_analysis_names_the_installed_package():
    """`from analysis import x` works in a clone, where analysis/ lies at the top, and fails from the
    wheel, where it is nsbench.analysis."""
    bad = []
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level else []
            bad += [(module, n) for n in names if n.split(".")[0] == "analysis"]
    assert not bad, bad


def test_the_graph_sees_computed_and_dunder_imports(tmp_path):
    """The readings the graph takes of the imports a name alone does not show: an upward one of
    these would otherwise pass every test above."""
    code = ("import importlib\n"
            "def f(x):\n    importlib.import_module(f'nsbench.launch.{x}')\n    __import__('nsbench.run.writer')\n"
            "    from analysis import stats\n    importlib.import_module(x)\n")
    path = tmp_path / "probe.py"
    path.write_text(code)
    found = imports("nsbench.core.probe", path)
    assert found == {"nsbench.launch", "nsbench.run.writer", "nsbench.analysis.stats"}, found


def test_analysis_never_imports_the_run_launch_or_bench_packages():
    """The figures and the report read results; they never run, launch or time anything."""
    bad = sorted((m, n) for m in GRAPH if m.startswith("nsbench.analysis") for n in GRAPH[m]
                 if package_of(n) in ("nsbench.run", "nsbench.launch", "nsbench.bench"))
    assert not bad, bad


def test_no_import_cycle_even_through_imports_inside_functions():
    """An import inside a function still means the two modules need each other: such a pair is one
    module in two files, or a piece that belongs lower down (e.g. bundle <-> results once)."""
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = "open"
        for n in sorted(GRAPH[m]):
            if state.get(n) == "open":
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack + [n])
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])
    assert not cycles, " | ".join(" -> ".join(c) for c in cycles)


def test_nsbench_itself_holds_packages_and_at_most_three_modules():
    flat = {m for m, p in MODULES.items() if p.parent == ROOT / "nsbench"}
    assert flat == FLAT and len(flat) <= 3, sorted(flat)
    listed = {name for layer in LAYERS for name in layer}
    packages = {f"nsbench.{p.parent.name}" for p in (ROOT / "nsbench").glob("*/__init__.py")} | {"nsbench.analysis"}
    assert packages <= listed, sorted(packages - listed)  # a new package takes its place in a layer


def test_tests_mirror_the_packages():
    """tests/<package>/test_<module>.py: a package's tests sit in a folder named after it (besides
    integration/, mutation/ and the whole-project checks at the top)."""
    folders = {p.name for p in (ROOT / "tests").iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    packages = {name.split(".")[1] for layer in LAYERS for name in layer if name.count(".") == 1}
    assert folders - {"integration", "mutation"} <= packages, sorted(folders - packages)
    top = sorted(p.name for p in (ROOT / "tests").glob("test_*.py"))
    assert top == ["test_architecture.py", "test_doc_commands.py", "test_docs.py"], top



def test_each_packages_test_file_is_named_after_one_of_its_modules():
    """tests/<package>/test_<module>.py, or test_<module>_<aspect>.py where one module's tests are
    many (the fast backend's parity and termination): a newcomer finds a module's tests by its name
    (`__main__`: test_main.py)."""
    wrong = []
    for path in sorted((ROOT / "tests").glob("*/test_*.py")):
        if path.parent.name in ("integration", "mutation"):
            continue
        package = "nsbench." + path.parent.name
        names = {m[len(package) + 1:].split(".")[0].strip("_") for m in MODULES if m.startswith(package + ".")}
        stem = path.stem.removeprefix("test_")
        if not any(stem == n or stem.startswith(n + "_") for n in names):
            wrong.append(str(path.relative_to(ROOT)))
    assert not wrong, f"test files named after no module of their package: {wrong}"


@pytest.mark.parametrize("module,path", sorted(MODULES.items()), **IDS)
def test_no_module_over_300_lines(module, path):
    assert len(path.read_text().splitlines()) <= 300, module
