"""A pytest plugin for `make mutation` only (pyproject's [tool.mutmut] loads it with -p).

mutmut runs the tests in its mutants/ copy of the repository, where `import nsbench` finds the
mutated nsbench/. The editable install, though, maps nsbench.analysis to the repository's own
analysis/ folder (pyproject's package-dir), so the report's statistics would be tested
unmutated. This binds every nsbench.analysis module to the mutants' top-level `analysis`
package, the name mutmut gave its mutants (analysis.stats...), so a test run knows which
tests reach them and which mutant is active."""

import importlib
import importlib.abc
import importlib.util
import sys
from pathlib import Path

import nsbench

HERE = Path(nsbench.__file__).resolve().parent.parent  # the repository nsbench was imported from


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """nsbench.analysis[.x] is the module analysis[.x], one object under two names."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname == "nsbench.analysis" or fullname.startswith("nsbench.analysis."):
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        return importlib.import_module(spec.name.removeprefix("nsbench."))

    def exec_module(self, module):
        pass  # already executed under its own name


def pytest_configure(config):
    """Install the alias before any test imports nsbench.analysis."""
    sys.path.insert(0, str(HERE))
    for name in [n for n in sys.modules if n == "nsbench.analysis" or n.startswith("nsbench.analysis.")]:
        del sys.modules[name]
    sys.meta_path.insert(0, _Alias())
    nsbench.analysis = importlib.import_module("nsbench.analysis")
