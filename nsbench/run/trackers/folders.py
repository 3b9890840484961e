"""A tracker's files in a run folder that held another config's run: kept, under another name."""

from __future__ import annotations

from pathlib import Path


def set_aside(folder: Path) -> Path | None:
    """Rename `folder` to `<name>.superseded-<k>` (the first k free) so the new config's run starts
    in an empty one; None when there was nothing to keep."""
    folder = Path(folder)
    if not folder.exists():
        return None
    k = 1
    while folder.with_name(f"{folder.name}.superseded-{k}").exists():
        k += 1
    target = folder.with_name(f"{folder.name}.superseded-{k}")
    folder.rename(target)
    return target
