"""The wheel's packages, found rather than listed (a hand-written list once left nsbench.run.trackers
out of the wheel). The rest of the build is declared in pyproject.toml; the clone's top-level
analysis/ and conf/ ship as nsbench.analysis and nsbench.conf ([tool.setuptools.package-dir])."""

from setuptools import find_namespace_packages, find_packages, setup

PACKAGES = [*find_packages(include=["nsbench", "nsbench.*"]),
            *find_namespace_packages(include=["hydra_plugins.*"], exclude=["*__pycache__*"]),
            "nsbench.conf",
            *(f"nsbench.{name}" for name in find_packages(include=["analysis", "analysis.*"]))]

setup(packages=PACKAGES)
