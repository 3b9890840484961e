"""Unpacking a results bundle (nsbench/results/bundle.py) into run folders again, so a relaunched sweep on
a fresh machine skips the runs the bundle holds (make unpack)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from nsbench.core.metrics import COLUMNS
from nsbench.results import integrity, run_folder
from nsbench.results.bundle import (BENCH_FILES, UNPACKED_BENCH, as_metrics_csv, inside, read_table, text_digest,
                                    unpacked_bench)
from nsbench.results.identity import kernels_text
from nsbench.results.run_folder import BEHAVIORS_FILE, LAUNCHES_FILE


def unpack(path, root, leave_out: str | None = None) -> int:
    """Run folders under `root` again (config, metrics.csv, run.json, behaviors.npz), so that a
    relaunched sweep on a fresh machine skips what the bundle already holds. Existing folders
    are left alone. `leave_out`: runs whose recorded kernels (identity.kernels_text) contain it
    ("unknown", "AVX512") are not written, so the relaunched sweep computes them again here, under
    this machine's kernels. Returns how many run folders were written."""
    import yaml

    from nsbench.core.atomic import atomic_write_text

    df, meta = read_table(path)
    root = Path(root)
    written = 0
    for run_dir, g in df.groupby("run_dir", sort=True):
        d = root / inside(path, run_dir)
        if (d / run_folder.RUN_FILE).exists() or (leave_out is not None and leave_out in kernels_text(g)):
            continue
        info = json.loads(g["run_json"].iloc[0])
        rows = g[[c for c in COLUMNS if c in g]].reset_index(drop=True)
        try:  # the bundle's rows must agree with its run.json before a new seal vouches for them
            integrity.check_rows(f"{path}: run {run_dir}", as_metrics_csv(rows), info)
        except integrity.DamagedRun as exc:
            warnings.warn(f"not unpacked, damaged: {exc}", stacklevel=2)
            continue
        (d / ".hydra").mkdir(parents=True, exist_ok=True)
        cfg = json.loads(g["config_json"].iloc[0])
        (d / run_folder.CONFIG_FILE).write_text(yaml.safe_dump(cfg, sort_keys=False))
        recorded = g["overrides_yaml"].iloc[0] if "overrides_yaml" in g else None
        sweep = g["sweep"].iloc[0]
        (d / run_folder.OVERRIDES_FILE).write_text(recorded if isinstance(recorded, str) else
                                                yaml.safe_dump([f"+sweep={sweep}"] if sweep else []))
        rows.to_csv(d / run_folder.METRICS_FILE, index=False)
        if "end_points" in g and g["end_points"].notna().any():
            kept = g[g["end_points"].notna()]
            dim = int(kept["end_dim"].iloc[0])
            arrays = {"generation": kept["generation"].to_numpy(),
                      "final": np.stack([np.asarray(p, np.float32).reshape(-1, dim) for p in kept["end_points"]]),
                      "returns": np.stack([np.asarray(r, np.float32) for r in kept["end_returns"]])}
            with open(d / BEHAVIORS_FILE, "wb") as f:
                np.savez(f, **arrays)
        if integrity.SEAL in info:  # the bundle's checksums vouched for the rows; the seal is now this file's
            info[integrity.SEAL] = integrity.seal(d / run_folder.METRICS_FILE)
        atomic_write_text(d / run_folder.RUN_FILE, json.dumps(info, sort_keys=True))  # last: only now is the folder complete
        written += 1

    for folder, grid in meta["grids"].items():  # the launches the bundle recorded, so a report reads the same grids
        log = root / folder / LAUNCHES_FILE
        if not log.exists():
            log.parent.mkdir(parents=True, exist_ok=True)
            log.write_text("".join(json.dumps({"points": grid["points"], "overrides": o.split(" ") if o else []}) + "\n"
                                   for o in (grid["overrides"] or [""])))
    unpacked = unpacked_bench(root)
    for name, rel in BENCH_FILES.items():  # for a report from this folder; marked as the bundle's, not made here
        text = meta["bench"].get(name)
        if text is not None and not (root / rel).exists():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_text(text)
            unpacked[rel] = {"bundle": str(Path(path).resolve()), "sha256": text_digest(text)}
            atomic_write_text(root / UNPACKED_BENCH, json.dumps(unpacked, indent=1, sort_keys=True) + "\n")
    return written
