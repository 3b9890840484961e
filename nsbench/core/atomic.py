"""The one way results are written: to a temp file in the same folder, fsync, rename.

Readers (a resumed run, the sweep summary, `analysis`) see the old file or the new one, never
half of one, even when the process is killed or the disk fills in the middle of a write. The
file gets the mode a plain open() would give it (0666 less the umask), not the temp file's
0600, so collaborators on a shared results folder can read it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable


def atomic_write(path: Path, write: Callable[[str], None], keep_previous: Path | None = None) -> None:
    """`write(tmp_path)` fills a temp file next to `path`, which then replaces `path` whole;
    keep_previous: where the file it replaces goes (the new one is already on disk by then, so a
    crash between the two renames leaves the old one there)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        os.chmod(tmp, 0o666 & ~current_umask())
        write(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        if keep_previous is not None and path.exists():
            os.replace(path, keep_previous)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        if exc.filename is None:  # a full disk's ENOSPC from write() or fsync() names no file: name it
            raise OSError(exc.errno, exc.strerror, str(path)) from exc
        raise
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def current_umask() -> int:
    """The process's umask (read by setting it and putting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
