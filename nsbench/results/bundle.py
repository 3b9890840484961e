"""Results bundles: every complete run under a folder in one Parquet file, so published numbers
travel with the repository and runs made on several machines can be combined. This module reads
them (tables.load reads a bundle through it); nsbench/results/packing.py writes them.

One row per (run, generation): the metrics, the run's folder relative to the packed root
(`run_dir`), its sweep, budget and grid point, its `config_hash` and seed, the resolved config
as dotted columns and as JSON (exact), run.json's fields (`run.` columns) and, where the run
kept behaviors.npz, each generation's end points. The file's metadata holds what is not a run:
each sweep folder's recorded grid (from Hydra's multirun.yaml) and the bench's novelty timings.

A run is identified by (config_hash, seed, its CPU kernels: run.kernels.*, nsbench/core/kernels.py).
Packing or merging keeps an identical duplicate once (identical: every metric equal but the timing
columns) and refuses two different results for one identity; one config and seed computed on
other kernels is a result of its own, kept in its own folder. The same runs give the same bytes with the same pyarrow and pandas (the file records
the writer's version, and pandas' string type decides a column's Parquet type).
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nsbench.core.metrics import COLUMNS
from nsbench.results import integrity, run_folder

if TYPE_CHECKING:  # pandas loads where a table is made, not at import: the sweep plan reads a bundle without it
    import pandas as pd

FORMAT = 1
SUFFIX = ".parquet"
BENCH_FILES = {"novelty": "bench/novelty.json"}  # bench results a report reads, relative to the root
# which bench files `unpack` wrote, from which bundle, with their SHA-256: a bundle's measurement is not
# one made here, and packs only into the bundle it came from (nsbench/results/packing.py)
UNPACKED_BENCH = "bench/unpacked.json"
META_KEY = b"nsbench"
END_POINTS = "end_points"  # tidy frames: each generation's (members + centre, d) end points, or None


def unpacked_bench(root) -> dict:
    """`unpack`'s record under the root: {bench file: {"bundle": its path, "sha256": of its text}}."""
    path = Path(root) / UNPACKED_BENCH
    return json.loads(path.read_text()) if path.exists() else {}


def text_digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def is_bundle(path) -> bool:
    return str(path).endswith(SUFFIX)


class BundleError(ValueError):
    """A bundle that cannot be made or read; the message names the file or runs at fault."""


# --- reading -------------------------------------------------------------------------------

def read_table(path) -> tuple[pd.DataFrame, dict]:
    """The bundle's rows as stored, and its metadata."""
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.exists():
        raise BundleError(f"{path}: no such bundle")
    try:
        table = pq.read_table(path, page_checksum_verification=True)  # a damaged page: an error, never a number
    except Exception as exc:  # noqa: BLE001 -- pyarrow raises several kinds for a damaged file
        raise BundleError(f"{path}: unreadable bundle ({type(exc).__name__}: {exc})") from exc
    raw = (table.schema.metadata or {}).get(META_KEY)
    if raw is None:
        raise BundleError(f"{path}: a Parquet file, but not an nsbench bundle (no '{META_KEY.decode()}' metadata)")
    return table.to_pandas(), _checked(path, raw)


def read_columns(path, columns: list[str]) -> dict[str, list]:
    """Some of a bundle's stored columns as lists (a null: None), pages checksummed as read_table's,
    its metadata checked: for what needs a few figures of every run (the plan's speeds), not each
    run's rows, nor pandas."""
    import pyarrow.parquet as pq

    metadata(path)
    try:
        # ParquetFile, not read_table: read_table's dataset layer imports pandas
        with pq.ParquetFile(path, page_checksum_verification=True) as f:
            return f.read(columns=columns).to_pydict()
    except Exception as exc:  # noqa: BLE001 -- pyarrow raises several kinds for a damaged file
        raise BundleError(f"{path}: unreadable bundle ({type(exc).__name__}: {exc})") from exc


def _checked(path, raw: bytes) -> dict:
    """The bundle's metadata, or one line saying what is wrong with it: a bundle is data, and every
    folder it names must lie inside the root it is unpacked into."""
    try:
        meta = json.loads(raw)
    except (ValueError, UnicodeDecodeError) as exc:
        raise BundleError(f"{path}: malformed bundle metadata ({type(exc).__name__}: {exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise BundleError(f"{path}: bundle format {found}, this nsbench reads format {FORMAT}")
    for key in ("grids", "bench"):
        if not isinstance(meta.get(key), dict):
            raise BundleError(f"{path}: malformed bundle metadata ('{key}' is not a mapping)")
    for folder, grid in meta["grids"].items():
        inside(path, folder)
        if not isinstance(grid, dict) or not all(_strings(grid.get(k)) for k in ("points", "overrides")):
            raise BundleError(f"{path}: malformed bundle metadata (the grid of {folder!r} is not lists of points and "
                              "overrides)")
    studies = meta.get("studies", {})
    if not isinstance(studies, dict) or not all(isinstance(v, list) for v in studies.values()):
        raise BundleError(f"{path}: malformed bundle metadata ('studies' is not a mapping of trial lists)")
    if not all(isinstance(v, str) for v in meta["bench"].values()):
        raise BundleError(f"{path}: malformed bundle metadata (a 'bench' result is not text)")
    for folder in meta.get("studies", {}):
        inside(path, folder)
    return meta


def _strings(value) -> bool:
    return isinstance(value, list) and all(isinstance(x, str) for x in value)


def inside(path, folder: str) -> str:
    """folder, if it is a relative path that stays inside the root it is unpacked into; else BundleError."""
    if not isinstance(folder, str) or not folder or Path(folder).is_absolute() or ".." in Path(folder).parts:
        raise BundleError(f"{path}: folder {folder!r} is outside the root; refusing to read the bundle")
    return folder


def metadata(path) -> dict:
    import pyarrow.parquet as pq

    try:
        raw = (pq.read_schema(path).metadata or {}).get(META_KEY)
    except Exception as exc:  # noqa: BLE001 -- pyarrow raises several kinds for a damaged file
        raise BundleError(f"{path}: unreadable bundle ({type(exc).__name__}: {exc})") from exc
    if raw is None:
        raise BundleError(f"{path}: a Parquet file, but not an nsbench bundle (no '{META_KEY.decode()}' metadata)")
    return _checked(path, raw)


def tidy(path, per: str = "generation", behaviors: bool = False, under: str | None = None, strict: bool = False,
         left_out: dict | None = None) -> pd.DataFrame:
    """What `tables.load` returns for the same runs in folders (run_dir relative to the packed
    root); under: only the runs of that folder (e.g. "sweeps/fig5/quick"), typed as loading that
    folder alone types them (no columns of other sweeps' configs)."""
    return tidy_rows(read_table(path)[0], per, behaviors, under, strict, left_out)


def tidy_rows(df: pd.DataFrame, per: str = "generation", behaviors: bool = False, under: str | None = None,
              strict: bool = False, left_out: dict | None = None):
    """tidy() over a bundle's table as read_table gives it. A run whose rows disagree with its run.json
    (nsbench.results.integrity.check_rows) is left out with a warning and added to `left_out` (run_dir ->
    why), as a damaged run folder is; strict=True raises DamagedRun instead."""
    import pandas as pd

    if under is not None:
        df = df[df["run_dir"].str.startswith(under.rstrip("/") + "/")]
    frames = []
    for run_dir, g in df.groupby("run_dir", sort=True):
        cfg = json.loads(g["config_json"].iloc[0])
        info = json.loads(g["run_json"].iloc[0])
        meta = {"run_dir": run_dir, "status": info.get("status"), "sweep": g["sweep"].iloc[0],
                "config_hash": info.get("config_hash"), **run_folder.run_fields(info),
                **run_folder.flatten(cfg)}
        rows = pd.DataFrame({c: g[c].to_numpy() for c in COLUMNS if c in g}).reset_index(drop=True)
        rows = as_metrics_csv(rows)
        try:
            integrity.check_rows(f"run {run_dir} of the bundle", rows, info)
        except integrity.DamagedRun as exc:  # named and left out, as a damaged run folder is
            if strict:
                raise
            warnings.warn(f"left out, damaged: {exc}", stacklevel=3)
            if left_out is not None:
                left_out[run_dir] = str(exc)
            continue
        if per == "run":
            summary = {k: info.get(k) for k in run_folder.RUN_SUMMARY}
            if "wall_time" in g and g["wall_time"].isna().any():
                summary["wall_seconds"] = float("nan")  # resumed before wall_time was checkpointed: the last piece's only
            frames.append(pd.DataFrame([{**meta, **summary}]))
            continue
        # the run's fields as one frame beside its rows: assign(**meta) inserted ~75 columns one at a
        # time per run, most of a bundle's load (the same values and dtypes)
        rows = pd.concat([rows, pd.DataFrame(meta, index=rows.index)], axis=1)
        if behaviors:
            rows[END_POINTS] = _end_points(g)
        frames.append(rows)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def as_metrics_csv(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows with the dtypes a metrics.csv of them gives (written and read back)."""
    import io

    import pandas as pd

    buf = io.StringIO()
    rows.to_csv(buf, index=False)
    buf.seek(0)
    return pd.read_csv(buf)


def _end_points(g: pd.DataFrame) -> list:
    if "end_points" not in g:
        return [None] * len(g)
    dims = g["end_dim"].to_numpy()
    return [None if p is None else np.asarray(p, dtype=np.float32).reshape(-1, int(d))
            for p, d in zip(g["end_points"], dims)]


def grids(path) -> dict:
    """Sweep folder (relative to the packed root) -> the grid point names recorded for it."""
    return {k: v["points"] for k, v in metadata(path)["grids"].items()}


def bench(path, name: str) -> str | None:
    return metadata(path)["bench"].get(name)
