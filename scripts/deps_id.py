"""What pip reads from this clone, as a short hash: the Makefile reinstalls .venv only when it
changes (a new dependency, extra, entry point or package; the Makefile's pins), not whenever
pyproject.toml is touched."""

import hashlib
import json
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def deps_id(pins: str) -> str:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    read = {"build-system": project.get("build-system"),
            "project": {k: v for k, v in project["project"].items() if k not in ("description", "readme")},
            "setuptools": project.get("tool", {}).get("setuptools"),
            "setup.py": (ROOT / "setup.py").read_text(), "pins": pins}
    return hashlib.sha256(json.dumps(read, sort_keys=True).encode()).hexdigest()[:12]


if __name__ == "__main__":
    print(deps_id(sys.argv[1] if len(sys.argv) > 1 else ""))
