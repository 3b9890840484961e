"""The audit trail a confirmatory verdict needs (conf/protocol): every run it uses was made from a
commit that holds the study's protocol as it reads now, with no uncommitted changes, and began after
the protocol was committed. A run that fails any of these is one whose design could have been chosen
with its results in view; the report then says which and why, and judges nothing from it.

Read from git (the checkout the report runs in) and from each run's run.json (git_commit, git_dirty,
started: nsbench/run/writer.py). Where there is no git history to read, nothing can be checked, and
the report says so rather than trust the runs.
"""

from __future__ import annotations

import functools
import json
import subprocess
from pathlib import Path


def _git(repo, *args) -> subprocess.CompletedProcess | None:
    try:
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None


def _where(path) -> tuple[Path, str] | None:
    """(the git checkout holding the file, the file's path in it), None outside git."""
    path = Path(path).resolve()
    top = _git(path.parent, "rev-parse", "--show-toplevel")
    if top is None or top.returncode != 0:
        return None
    return Path(top.stdout.strip()), path.relative_to(Path(top.stdout.strip()).resolve()).as_posix()


def uncommitted(path) -> str | None:
    """Why the protocol file is not as committed ("not committed", "has uncommitted changes"); None when it is."""
    where = _where(path)
    tracked = where and _git(where[0], "ls-files", "--error-unmatch", where[1])
    if not tracked or tracked.returncode != 0:
        return "not committed to git"
    diff = _git(where[0], "diff", "--quiet", "HEAD", "--", where[1])
    return "has uncommitted changes" if diff is None or diff.returncode != 0 else None


def declared_at(repo, rel: str) -> tuple[str, float] | None:
    """The commit that gave the protocol file its present content, and that commit's time."""
    out = _git(repo, "log", "-1", "--format=%H %ct", "--", rel)
    if out is None or out.returncode != 0 or not out.stdout.strip():
        return None
    sha, when = out.stdout.split()
    return sha, float(when)


@functools.lru_cache(maxsize=None)
def _holds(repo, commit: str, declared: str, rel: str, text: str) -> str | None:
    """Why a run's commit does not hold the protocol as it reads now (None: it does)."""
    known = _git(repo, "cat-file", "-e", f"{commit}^{{commit}}")
    if known is None or known.returncode != 0:
        return f"made from commit {commit[:12]}, which is not in this history"
    there = _git(repo, "show", f"{commit}:{rel}")
    if there is None or there.returncode != 0:
        return f"made from commit {commit[:12]}, which has no {rel}: the run is older than its protocol"
    if there.stdout != text:
        return f"made from commit {commit[:12]}, whose {rel} differs from the present one: the protocol changed"
    ancestor = _git(repo, "merge-base", "--is-ancestor", declared, commit)
    if ancestor is None or ancestor.returncode != 0:
        return f"made from commit {commit[:12]}, which does not descend from the protocol's commit {declared[:12]}"
    return None


def reasons(path, runs) -> dict:
    """run_dir -> why it cannot count for the protocol at `path` (None: it can). runs: rows with
    run_dir and run_pieces (run.json's pieces: each stretch of a resumed run, its commit, git_dirty and
    start), or, for a run made before pieces were recorded, run_git_commit, run_git_dirty, run_started."""
    where = _where(path)
    at = where and not uncommitted(path) and declared_at(*where)
    if not at:
        return {r.run_dir: f"no git history here holds {path} as it reads now: the runs cannot be checked against it"
                for r in runs}
    (repo, rel), (declared, when) = where, at
    text = Path(path).read_text()
    out = {}
    for r in runs:
        pieces = json.loads(r.run_pieces) if isinstance(getattr(r, "run_pieces", None), str) else \
            [{"git_commit": r.run_git_commit, "git_dirty": r.run_git_dirty, "began": r.run_started}]
        why = [_piece(repo, p, declared, when, rel, text) for p in pieces]  # every piece of a resumed run
        out[r.run_dir] = next((w for w in why if w), None)
    return out


def _piece(repo, piece: dict, declared: str, when: float, rel: str, text: str) -> str | None:
    commit, dirty, began = piece.get("git_commit"), piece.get("git_dirty"), piece.get("began")
    if not isinstance(commit, str) or not commit:
        return "made from no recorded commit"
    if dirty is not False:
        return (f"made from a checkout of {commit[:12]} with uncommitted changes" if dirty is True
                else f"made from {commit[:12]} without a record of uncommitted changes")
    if not (isinstance(began, (int, float)) and began > when):
        return f"begun before the protocol's commit {declared[:12]}"
    return _holds(repo, commit, declared, rel, text)


@functools.lru_cache(maxsize=None)
def _declared_hash(overrides: tuple, seed: int) -> str:
    from nsbench.config import config_hash
    from nsbench.config.store import compose_config

    cfg = compose_config(list(overrides))
    return config_hash({**cfg, "seed": seed})


def declared_configs(protocol, runs) -> dict:
    """run_dir -> why it is not one of the runs the protocol declares (None: it is): its config must be
    the one `make study` gives its task, method and seed (the same config_hash), one run per seed.
    runs: a frame with run_dir, env.name, method.name, seed, config_hash."""
    ev = protocol.evaluation or {}
    extra = (f"evaluation.episodes={ev['episodes']}", f"evaluation.seed={ev['seed']}") if ev else ()
    out, seen = {}, {}
    for r in runs.to_dict("records"):
        task, method, seed = r["env.name"], r["method.name"], int(r["seed"])
        want = _declared_hash((f"budget={protocol.budget}", f"env={task}", f"method={method}", *extra), seed)
        if r.get("config_hash") != want:
            out[r["run_dir"]] = (f"{r['run_dir']} is not the declared run of its task, method and seed (config_hash "
                                 f"{r.get('config_hash')}, the protocol's {want})")
        elif (task, method, seed) in seen:
            out[r["run_dir"]] = f"two runs of {task} {method} seed {seed} ({seen[(task, method, seed)]}, {r['run_dir']})"
        else:
            out[r["run_dir"]] = None
        seen.setdefault((task, method, seed), r["run_dir"])
    return out
