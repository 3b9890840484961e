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


def _owners(md) -> dict:
    """{module file: the distributions whose RECORD lists it}, cached in the temp folder under the
    installed distributions' names and versions (every process of a check starts with this)."""
    import hashlib
    import json
    import tempfile

    dists = list(md.distributions())
    installed = sorted((str(getattr(d, "_path", d.metadata["Name"])), d.version) for d in dists)
    key = hashlib.sha256(repr(installed).encode()).hexdigest()[:16]
    cache = os.path.join(tempfile.gettempdir(), f"nsbench-gpu-machine-{key}.json")
    try:
        with open(cache) as f:
            return json.load(f)
    except (OSError, ValueError):
        pass
    owner = {}
    for dist in dists:
        for f in dist.files or ():
            if f.suffix in (".py", ".so", ".pyd"):
                owner.setdefault(os.path.realpath(dist.locate_file(f)), []).append(dist.metadata["Name"])
    tmp = f"{cache}.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(owner, f)
    os.replace(tmp, cache)
    return owner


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
    owner = _owners(md)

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
            dists = owner.get(origin, [])
            if any(norm(d) in allowed for d in dists):  # a file two distributions list: either will do
                return None
            why = f"its distribution {', '.join(dists)} is neither carried nor on the GPU machine" if dists else \
                "no distribution records its file"
            raise ModuleNotFoundError(f"No module named {name!r} ({why})", name=name)

    sys.meta_path.insert(0, GPUMachine())


if _ALLOWED:
    _install(_ALLOWED)
