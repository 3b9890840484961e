"""Python as on the GPU machine: with GPU_MACHINE_PACKAGES set (comma-separated distribution
names: the image's, scripts/gpu_image.txt, and the carried wheels', scripts/gpu_wheels.txt), a
module may be imported only if the file it loads from belongs to one of them (by each
distribution's RECORD), is the standard library's, or is this repository's own code. So a
submodule is judged by its own distribution (mujoco.mjx by mujoco-mjx, not by mujoco), and a file
that no distribution records is refused. Put this folder first on PYTHONPATH: Python imports
sitecustomize at start-up, so every process of scripts/gpu_check.sh runs under it
(tests/integration/test_gpu_check.py)."""

import os
import sys

_ALLOWED = os.environ.get("GPU_MACHINE_PACKAGES")


def _install(allowed_names: str) -> None:
    import importlib.abc
    import importlib.machinery
    import importlib.metadata as md
    import re
    import sysconfig

    def norm(name):
        return re.sub(r"[-_.]+", "-", name).lower()

    allowed = {norm(n) for n in allowed_names.split(",") if n}
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))))
    ours = tuple(os.path.join(root, d) + os.sep for d in ("nsbench", "tests", "hydra_plugins"))
    stdlib = tuple(os.path.realpath(sysconfig.get_paths()[k]) + os.sep for k in ("stdlib", "platstdlib"))
    owner = {}
    for dist in md.distributions():
        for f in dist.files or ():
            if f.suffix in (".py", ".so", ".pyd"):
                owner[os.path.realpath(dist.locate_file(f))] = dist.metadata["Name"]

    class GPUMachine(importlib.abc.MetaPathFinder):
        busy = False

        def find_spec(self, name, path=None, target=None):
            if self.busy or name.partition(".")[0] in sys.stdlib_module_names:
                return None
            self.busy = True
            try:
                spec = importlib.machinery.PathFinder.find_spec(name, path)
            finally:
                self.busy = False
            if spec is None or spec.origin in (None, "built-in", "frozen"):  # a namespace: its modules are judged
                return None
            origin = os.path.realpath(spec.origin)
            if origin.startswith(ours) or (origin.startswith(stdlib) and "site-packages" not in origin):
                return None
            dist = owner.get(origin)
            if dist is not None and norm(dist) in allowed:
                return None
            why = f"its distribution {dist} is neither carried nor on the GPU machine" if dist else \
                "no distribution records its file"
            raise ModuleNotFoundError(f"No module named {name!r} ({why})", name=name)

    sys.meta_path.insert(0, GPUMachine())


if _ALLOWED:
    _install(_ALLOWED)
