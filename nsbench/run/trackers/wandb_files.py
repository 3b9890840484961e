"""Read a W&B run's local transaction logs (wandb/<offline-run-...>/run-<id>.wandb): the records
`wandb sync` uploads. The W&B client has no reader of its own any more (wandb-core writes them),
so this follows their format: a 7-byte header (':W&B', 0xBEE1, version 0), then LevelDB-style
log blocks of 32 KiB whose chunks (crc32c, length, type) carry protobuf `Record`s.

Used to resume a run without logging a step twice, and by the tests to read back what was logged."""

from __future__ import annotations

import json
import struct
from pathlib import Path

HEADER = struct.Struct("<4sHB")
CHUNK = struct.Struct("<IHB")
BLOCK = 32768
FULL, FIRST, MIDDLE, LAST = 1, 2, 3, 4


def records(path: Path):
    """Every Record of one .wandb file, in order (a chunk cut short by a kill ends the file)."""
    from wandb.proto import wandb_internal_pb2

    data = Path(path).read_bytes()
    ident, magic, _ = HEADER.unpack_from(data, 0)
    if ident != b":W&B" or magic != 0xBEE1:
        raise ValueError(f"{path}: not a W&B transaction log")
    pos, pending = HEADER.size, b""
    while pos + CHUNK.size <= len(data):
        left = BLOCK - pos % BLOCK
        if left < CHUNK.size:  # a block's tail too short for a chunk header is padding
            pos += left
            continue
        _, length, kind = CHUNK.unpack_from(data, pos)
        pos += CHUNK.size
        if kind == 0:  # zero padding to the end of the block
            pos += left - CHUNK.size
            continue
        if pos + length > len(data):
            return
        pending += data[pos: pos + length]
        pos += length
        if kind in (FULL, LAST):
            record = wandb_internal_pb2.Record()
            record.ParseFromString(pending)
            pending = b""
            yield record


def run_files(folder: Path, run_id: str) -> list[Path]:
    """The transaction logs of one run id under a wandb/ folder, oldest first (one per process).

    A folder is <mode>-<YYYYMMDD_HHMMSS>-<id>, and W&B adds -1, -2, ... when a process of the same
    run starts within the same second (a resume right after an interrupt): those count too."""
    order = {}
    for path in Path(folder).glob(f"*-{run_id}*/run-{run_id}.wandb"):
        stem, _, suffix = path.parent.name.rpartition(f"-{run_id}")
        if suffix == "" or (suffix[:1] == "-" and suffix[1:].isdigit()):
            order[path] = (stem.rpartition("-")[2], int(suffix[1:] or 0))  # start second, then -N
    return sorted(order, key=order.get)


def history(folder: Path, run_id: str) -> list[dict]:
    """Every logged history row of a run, over all its processes: {key: value, '_step': step}."""
    rows = []
    for path in run_files(folder, run_id):
        for record in records(path):
            if record.WhichOneof("record_type") == "history":
                rows.append({(item.key or "/".join(item.nested_key)): json.loads(item.value_json)
                             for item in record.history.item})
    return rows


def exit_codes(folder: Path, run_id: str) -> list[int]:
    """The exit code each process of the run finished with (0: complete)."""
    return [record.exit.exit_code for path in run_files(folder, run_id) for record in records(path)
            if record.WhichOneof("record_type") == "exit"]
