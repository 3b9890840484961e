"""One owner per run folder: an OS file lock on <run dir>/.lock, held while the run runs and
released by the OS when its process ends, however it ends (kill -9 included). A run that ends
(complete, failed or interrupted) removes the file while it still holds the lock, so a finished
folder keeps no .lock; a process that locked the file just before it was removed sees that it
holds a lock on no file and takes the folder's new one instead.

flock(2). On NFS, Linux implements flock as an NFS byte-range lock (NFSv4, or NFSv3 with
lockd), so it holds across nodes; on Lustre it needs the `flock` mount option. Where locks are
not supported the run goes on without one and says so.
"""

from __future__ import annotations

import fcntl
import logging
import os
from pathlib import Path

from nsbench.results.run_folder import LOCK_FILE

log = logging.getLogger("nsbench")


class RunLocked(RuntimeError):
    """Another process holds this run folder."""


class RunLock:
    def __init__(self, run_dir: Path):
        self.path = Path(run_dir) / LOCK_FILE
        self.fd = None

    def acquire(self) -> "RunLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise RunLocked(f"{self.path.parent} is being run by another process (pid {owner})") from None
            except OSError as exc:  # a file system without locks: go on, unguarded
                log.warning(f"{self.path}: no file lock on this file system ({exc.strerror}); not guarded")
                break
            if _is_the_file(fd, self.path):
                break
            os.close(fd)  # its owner removed it as it finished: lock the folder's file as it is now
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is not None:
            if _is_the_file(self.fd, self.path):
                try:
                    self.path.unlink()  # still locked: nobody else holds this file
                except OSError:
                    pass  # a read-only or gone folder: the lock goes with the descriptor anyway
            os.close(self.fd)  # closing drops the lock
            self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _is_the_file(fd: int, path: Path) -> bool:
    """Whether the open file `fd` is still the one at `path` (not removed or replaced)."""
    try:
        return os.path.samestat(os.fstat(fd), os.stat(path))
    except OSError:
        return False


def is_held(run_dir: Path) -> bool:
    """True while some process runs this folder (its lock cannot be taken)."""
    path = Path(run_dir) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # none: nobody runs it (a finished run removed it)
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)
