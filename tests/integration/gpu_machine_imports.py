"""A step of nsbench.bench.gpu_check as on the GPU machine: only the packages of its image
(scripts/gpu_image.txt) and of the carried wheels (scripts/gpu_wheels.txt) importable, whatever
else this environment has. `python gpu_machine_imports.py NAME,NAME,... STEP OUT_DIR`, the
distributions allowed first; tests/integration/test_gpu_check.py runs it."""
import importlib.abc
import importlib.metadata as md
import re
import sys


def norm(name):
    return re.sub(r"[-_.]+", "-", name).lower()


allowed = {norm(n) for n in sys.argv[1].split(",")}
owners_of = md.packages_distributions()
OURS = ("nsbench", "tests")
OUR_PLUGINS = ("nsbench_fleet_launcher", "nsbench_optuna_sweeper")


class Blocker(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        top, _, rest = name.partition(".")
        if top in sys.stdlib_module_names or top in OURS:
            return None
        if top == "hydra_plugins":
            if rest and rest.partition(".")[0] not in OUR_PLUGINS:
                raise ModuleNotFoundError(f"No module named {name!r} (not on the GPU machine)", name=name)
            return None
        owners = {norm(d) for d in owners_of.get(top, [])}
        if owners and not owners & allowed:
            raise ModuleNotFoundError(f"No module named {top!r} (its distribution {', '.join(sorted(owners))} is "
                                      "neither carried nor on the GPU machine)", name=top)
        return None


sys.meta_path.insert(0, Blocker())
from nsbench.bench.gpu_check import main  # noqa: E402

main(sys.argv[2:])
