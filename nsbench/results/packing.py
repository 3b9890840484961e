"""Writing results bundles (nsbench/results/bundle.py reads them): pack the complete runs of results
folders (and bundles) into one, and merge bundles (unpacking.py turns one into run folders again).
Which copies are one run: identity.py. Beside the runs, the metadata keeps each sweep folder's
recorded grid, the bench's novelty timings, and each tuning study's finished trials in order
(the tuning curve: the order lives in Optuna's database, not in the run folders).
"""

from __future__ import annotations

import fnmatch
import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from nsbench.results import run_folder, tables
from nsbench.results.bundle import (BENCH_FILES, FORMAT, META_KEY, BundleError, is_bundle, read_table, text_digest,
                                    unpacked_bench)
from nsbench.results.identity import deduplicate, replaced
from nsbench.results.run_folder import BEHAVIORS_FILE, LAUNCHES_FILE, DamagedRun

MULTIRUN_FILE = "multirun.yaml"


def _launch_overrides(overrides) -> list[str]:
    """A launch's task overrides without those that change only how it is shown or where it runs."""
    from nsbench.config.schema import PRESENTATION_KEYS

    skip = {*PRESENTATION_KEYS, "launcher", "rerun"}
    return sorted(o for o in overrides if o.lstrip("+~").partition("=")[0].split(".")[0] not in skip)


def recorded_grid(sweep_dir: Path) -> dict | None:
    """The grid points every recorded launch of a sweep folder asked for (their union:
    sweep_summary's launches.jsonl, and Hydra's multirun.yaml of the last launch), with the
    launches' overrides; None if nothing was ever launched there."""
    from omegaconf import OmegaConf

    from nsbench.config.sweep_grid import point_names, typed_overrides

    sweep_dir = Path(sweep_dir)
    points, overrides, found = set(), set(), False
    log = sweep_dir / LAUNCHES_FILE
    if log.exists():
        for line in log.read_text().splitlines():
            if line.strip():
                launch = json.loads(line)
                points.update(launch["points"])
                overrides.add(" ".join(_launch_overrides(launch["overrides"])))
                found = True
    p = sweep_dir / MULTIRUN_FILE
    if p.exists():
        try:
            config = OmegaConf.load(p)
            points.update(point_names(config))
            overrides.add(" ".join(_launch_overrides(typed_overrides(config))))
            found = True
        except Exception as exc:  # noqa: BLE001 -- any unreadable record is named, not guessed at
            raise BundleError(f"{p}: unreadable sweep record ({type(exc).__name__}: {exc})") from exc
    return {"points": sorted(points), "overrides": sorted(overrides)} if found else None


def _grids(root: Path) -> dict:

    out = {}
    folders = {p.parent for p in [*root.rglob(MULTIRUN_FILE), *root.rglob(LAUNCHES_FILE)]}
    for folder in sorted(folders):
        grid = recorded_grid(folder)
        if grid:
            out[folder.relative_to(root).as_posix()] = grid
    return out


def _run_rows(root: Path, run_dir: Path) -> pd.DataFrame:
    info = run_folder.read_run_json(run_dir)
    cfg = run_folder.read_config(run_dir)
    metrics = tables.check_metrics(run_dir, info)
    rel = run_dir.relative_to(root).as_posix()
    parts = rel.split("/")
    in_sweep = len(parts) >= 4 and parts[0] == "sweeps"
    flat_info = run_folder.flatten({k: v for k, v in info.items()}, "run.")
    rows = metrics.assign(
        run_dir=rel,
        sweep=run_folder.sweep_of(run_dir),
        budget=(cfg.get("budget") or {}).get("name"),
        grid_point=parts[-1] if in_sweep else None,
        config_hash=info.get("config_hash"),
        config_json=json.dumps(cfg, sort_keys=True, default=str),
        overrides_yaml=(run_dir / run_folder.OVERRIDES_FILE).read_text() if (run_dir / run_folder.OVERRIDES_FILE).exists()
        else None,
        run_json=json.dumps(info, sort_keys=True, default=str),
        **{f"cfg.{k}": _cell(v) for k, v in run_folder.flatten(cfg).items()},
        **{k: _cell(v) for k, v in flat_info.items()},
    )
    behaviors = run_dir / BEHAVIORS_FILE
    if behaviors.exists():
        b = run_folder.read_behaviors(run_dir)
        by_gen = dict(zip(b["generation"].tolist(), range(len(b["generation"]))))
        rows["end_points"] = [b["final"][by_gen[g]].reshape(-1).tolist() if g in by_gen else None
                              for g in rows["generation"]]
        rows["end_returns"] = [b["returns"][by_gen[g]].tolist() if g in by_gen else None for g in rows["generation"]]
        rows["end_dim"] = int(b["final"].shape[-1])
    return rows


def _cell(v):
    """A config or run.json value as a Parquet cell: numbers and text as they are, anything else as text."""
    return v if v is None or isinstance(v, (bool, int, float, str)) else str(v)


def _studies(root: Path, include=()) -> dict:
    """Each tuning study's finished trials under the root (nsbench/launch/tuning.py), by sweep folder."""
    from nsbench.results.studies import STUDY_FILE, study_record

    return {db.parent.relative_to(root).as_posix(): study_record(db.parent) for db in sorted(root.rglob(STUDY_FILE))
            if _included(db.parent.relative_to(root).as_posix() + "/", include)}


def _merge_studies(studies: dict, more: dict) -> None:
    """A study's trials from two sources: equal, or one the other's first trials (it went on)."""
    for folder, trials in more.items():
        have = studies.get(folder, [])
        short, long = sorted((have, trials), key=len)
        if long[:len(short)] != short:
            raise BundleError(f"two different tuning studies for {folder} among the inputs: keep one")
        studies[folder] = long


def _merge_meta(metas: list[dict]) -> dict:
    grids: dict = {}
    bench: dict = {}
    studies: dict = {}
    for meta in metas:
        _merge_studies(studies, meta.get("studies", {}))
        for folder, grid in meta.get("grids", {}).items():
            g = grids.setdefault(folder, {"points": [], "overrides": []})
            g["points"] = sorted(set(g["points"]) | set(grid["points"]))
            g["overrides"] = sorted(set(g["overrides"]) | set(grid["overrides"]))
        for name, text in meta.get("bench", {}).items():
            if name in bench and bench[name] != text:
                raise BundleError(f"two different bench results '{name}' among the inputs: keep one (pack its root "
                                  "without the other's bench/ folder)")
            bench[name] = text
    return {"format": FORMAT, "grids": grids, "bench": bench, **({"studies": studies} if studies else {})}


def _write(frames: list[pd.DataFrame], meta: dict, out: Path) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not frames:
        raise BundleError("no complete run to pack")
    df = pd.concat(frames, ignore_index=True)
    df = df[sorted(df.columns)].sort_values(["run_dir", "generation"], kind="stable").reset_index(drop=True)
    for c in df.columns:  # a column of mixed kinds (numbers beside text) is kept as text
        if df[c].dtype == object and c not in ("end_points", "end_returns"):
            kinds = {type(v) for v in df[c] if v is not None and not (isinstance(v, float) and np.isnan(v))}
            if len(kinds) > 1:
                df[c] = [None if v is None or (isinstance(v, float) and np.isnan(v)) else str(v) for v in df[c]]
    table = pa.Table.from_pandas(df, preserve_index=False)
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta, sort_keys=True).encode()})
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    try:
        pq.write_table(table, tmp, compression="zstd", use_dictionary=True, write_statistics=False,
                       write_page_checksum=True)  # CRC32 per page: read_table verifies every page
        tmp.replace(out)  # never a half-written bundle under the real name
    finally:
        tmp.unlink(missing_ok=True)
    return out


def _included(rel: str, include) -> bool:
    return not include or any(fnmatch.fnmatchcase(rel, pattern) for pattern in include)


def _bench(root: Path, out) -> dict:
    """The bench results measured under the root. One `unpack` wrote from a bundle, still as it wrote it,
    goes only back into that bundle: packed into another (a quick bundle's timings into the paper
    bundle, whose report judges claim 6 from them) it is named and left out."""
    unpacked, bench = unpacked_bench(root), {}
    for name, rel in BENCH_FILES.items():
        if not (root / rel).exists():
            continue
        text, came = (root / rel).read_text(), unpacked.get(rel)
        if (came and came["sha256"] == text_digest(text)
                and (out is None or Path(came["bundle"]) != Path(out).resolve())):
            warnings.warn(f"left out {root / rel}: unpacked from {came['bundle']}, not measured here "
                          f"(run make bench to measure it here)", stacklevel=3)
            continue
        bench[name] = text
    return bench


def _from_folder(root: Path, include=(), out=None) -> tuple[list[tuple[str, pd.DataFrame]], dict]:
    root = Path(root)
    if not root.is_dir():
        raise BundleError(f"{root}: no such results folder")
    runs = []
    for d in run_folder.run_dirs(root):
        try:
            info = run_folder.read_run_json(d)
            if (info or {}).get("status") == "complete" and _included(d.relative_to(root).as_posix(), include):
                runs.append((str(root), _run_rows(root, d)))
        except DamagedRun as exc:  # never published: named, left out, the rest packed
            warnings.warn(f"left out, damaged: {exc}", stacklevel=2)
    grids = {k: v for k, v in _grids(root).items() if _included(k + "/", include)}
    return runs, {"grids": grids, "bench": _bench(root, out), "studies": _studies(root, include)}


def _from_bundle(path: Path, include=()) -> tuple[list[tuple[str, pd.DataFrame]], dict]:
    """A bundle's runs (those `include` matches, by run_dir); one whose rows disagree with its run.json is
    named and left out, never repacked under fresh page checksums."""
    from nsbench.results.bundle import tidy_rows

    df, meta = read_table(path)
    whole = set(tidy_rows(df, per="run")["run_dir"]) if len(df) else set()
    runs = [(str(path), g.reset_index(drop=True)) for name, g in df.groupby("run_dir", sort=True) if name in whole and _included(name, include)]
    if include:  # its records of the sweep folders left out go too
        meta = {**meta, **{key: {k: v for k, v in meta.get(key, {}).items() if _included(k + "/", include)}
                           for key in ("grids", "studies") if key in meta}}
    return runs, meta


def _gather(sources, include=(), whole=None, out=None) -> tuple[list, list]:
    """Runs and records of every source; `include` filters them all but the bundle `whole` (packed onto)."""
    runs, metas = [], []
    for s in sources:
        chosen = () if whole is not None and Path(s) == Path(whole) else include
        r, m = _from_bundle(Path(s), chosen) if is_bundle(s) else _from_folder(Path(s), chosen, out)
        runs += r
        metas.append(m)
    return runs, metas


def pack(sources, out, onto: bool = True, include=(), replace: bool = False) -> Path:
    """Every complete run of the folders (and bundles) in `sources` into the bundle `out`; an
    existing `out` is merged in first when `onto`. `include`: glob patterns of run folders
    relative to their root (e.g. "sweeps/*/quick/*"), of folders and bundles alike (the bundle packed
    onto is kept whole); none: every run. `replace`: a source's run
    takes the place of the bundle's run in the same folder (a re-run of it: the same config and
    seed), where the two would otherwise be refused as two runs of one grid point."""
    sources = list(sources)
    if replace and not Path(out).exists():
        raise BundleError(f"--replace: {out}: no such bundle to replace runs in")
    onto = (onto or replace) and Path(out).exists()  # replacing swaps runs inside the bundle
    if onto:  # the bundle first, once, however a source spells its path
        sources = [out, *(s for s in sources if Path(s).resolve() != Path(out).resolve())]
    runs, metas = _gather(sources, include, whole=out if onto else None, out=out)
    if replace:  # the bundle's runs come first (sources[0]); its records are the published ones, kept as
        # they are (a re-run's own launch, e.g. one task of the sweep, is not how the sweep was launched)
        n = sum(1 for source, _ in runs if source == str(Path(out)))
        runs = replaced(runs[:n], runs[n:]) + runs[n:]
        metas = metas[:1]
    if onto:  # a bench result packed onto the bundle is a re-measurement: it replaces the bundle's
        newer = {name for meta in metas[1:] for name in meta.get("bench", {})}
        metas[0] = {**metas[0], "bench": {n: t for n, t in metas[0].get("bench", {}).items() if n not in newer}}
    return _write(deduplicate(runs), _merge_meta(metas), Path(out))


def merge(bundles, out) -> Path:
    """The bundles' runs in one bundle (identical duplicates once; conflicts are an error)."""
    bad = [str(b) for b in bundles if not is_bundle(b)]
    if bad:
        raise BundleError(f"not a bundle (*.parquet): {', '.join(bad)}")
    return pack(bundles, out, onto=False)
