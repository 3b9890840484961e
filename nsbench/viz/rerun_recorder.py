"""The only module that imports rerun. The trainer hands it plain arrays each generation.

rerun-sdk changes its API almost every minor release; this adapter is written against 0.41
(pinned in pyproject). Entity layout:
  /paths/population      the population's display paths (torso x-z, or pole tip x-z), coloured
                         by novelty (by return for ES), labelled with the member index
  /paths/centre          the centre policy's path, highlighted
  /behavior/population   the same generation's behaviour characteristics (first two BC dims)
  /behavior/archive      faded points: the last BC point of each archived behaviour
  /metrics/<name>        scalars: returns, novelty, reward pressure w, AE loss
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from matplotlib import colormaps

from nsbench.metrics import PANELS

log = logging.getLogger("nsbench")
RECORDING_FILE = "recording.rrd"


def sanitize(text: str) -> str:
    """Rerun ids and entity names: keep letters, digits, '-', '_' and '.'; map the rest to '_'."""
    return re.sub(r"[^A-Za-z0-9_.\-]+", "_", text).strip("_") or "run"


def has_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial2DView(origin="/paths", name="population paths"),
                         rrb.Spatial2DView(origin="/behavior", name="behaviour space + archive")),
            rrb.Vertical(rrb.TimeSeriesView(origin="/metrics/returns", name="returns"),
                         rrb.TimeSeriesView(origin="/metrics/novelty", name="novelty"),
                         rrb.TimeSeriesView(origin="/metrics/pressure", name="reward pressure w / AE loss")),
            column_shares=[3, 2]),
        collapse_panels=True)


def _wait_for_port(host: str, port: int, timeout: float = 20.0) -> bool:
    end = time.time() + timeout
    while time.time() < end:
        with socket.socket() as s:
            if s.connect_ex((host, port)) == 0:
                return True
        time.sleep(0.2)
    return False


def _colors(values: np.ndarray) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(v)
    lo, hi = (v[finite].min(), v[finite].max()) if finite.any() else (0.0, 1.0)
    t = np.where(finite, (v - lo) / (hi - lo if hi > lo else 1.0), 0.0)
    return (colormaps["viridis"](t) * 255).astype(np.uint8)


class RerunRecorder:
    """A trainer callback that logs to one Rerun recording (and always to recording.rrd)."""

    def __init__(self, mode: str, run_dir: Path, *, application_id: str, recording_id: str, bc_dim: int,
                 behavior_length: int, every: int = 1, max_paths: int = 50, archive_points: int = 500,
                 address: str | None = None, web_port: int = 9090, grpc_port: int = 9876, bind: str = "127.0.0.1"):
        self.mode, self.every, self.max_paths, self.archive_points = mode, every, max_paths, archive_points
        self.bc_dim, self.length = bc_dim, behavior_length
        self.path = Path(run_dir) / RECORDING_FILE
        self.server = None
        self.rec = rr.RecordingStream(application_id, recording_id=recording_id)
        bp = blueprint()
        sinks = [rr.sinks.FileSink(str(self.path))]
        if mode == "spawn":
            if has_display():
                self.rec.spawn(port=grpc_port, connect=False, default_blueprint=bp)
                sinks.append(rr.sinks.GrpcSink(f"rerun+http://127.0.0.1:{grpc_port}/proxy"))
            else:
                log.warning(f"rerun=spawn: no display found; recording to {self.path} only "
                            "(use rerun=save, or rerun=serve for a web viewer)")
        elif mode == "connect":
            sinks.append(rr.sinks.GrpcSink(address or f"rerun+http://127.0.0.1:{grpc_port}/proxy"))
        elif mode == "serve":
            self.server = self._start_server(bind, grpc_port, web_port)
            sinks.append(rr.sinks.GrpcSink(f"rerun+http://{bind}:{grpc_port}/proxy"))
            log.info(f"rerun web viewer: http://{bind}:{web_port}/?url=rerun%2Bhttp%3A%2F%2F{bind}%3A{grpc_port}%2Fproxy")
        self.rec.set_sinks(*sinks, default_blueprint=bp)
        self._static()

    @staticmethod
    def _start_server(bind: str, grpc_port: int, web_port: int):
        """The rerun CLI from the wheel, bound to `bind` (localhost by default). It outlives the
        run so the recording stays browsable; stop it with Ctrl-C or `kill`."""
        exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
        proc = subprocess.Popen([exe, "--serve-web", "--bind", bind, "--port", str(grpc_port),
                                 "--web-viewer-port", str(web_port)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        if not _wait_for_port(bind, grpc_port):
            proc.kill()
            raise RuntimeError(f"rerun=serve: the viewer server did not start on {bind}:{grpc_port}")
        return proc

    def _static(self) -> None:
        for panel, names in PANELS.items():
            for k in names:
                self.rec.log(f"/metrics/{panel}/{k}", rr.SeriesLines(names=[k]), static=True)

    def on_generation(self, record) -> None:
        m = record.metrics
        g = record.generation
        self.rec.set_time("generation", sequence=g)
        for panel, names in PANELS.items():
            for k in names:
                if np.isfinite(m[k]):
                    self.rec.log(f"/metrics/{panel}/{k}", rr.Scalars(m[k]))
        if g % self.every:
            return
        pop = record.population
        colour_by = record.novelty if np.isfinite(m["novelty_mean"]) else pop.returns
        idx = np.arange(len(pop.returns))[: self.max_paths]
        colors = _colors(np.asarray(colour_by)[idx])
        labels = [str(i) for i in idx]
        if np.isfinite(pop.traces).all():
            self.rec.log("/paths/population", rr.LineStrips2D(pop.traces[idx], colors=colors, labels=labels,
                                                               radii=rr.Radius.ui_points(1.0)))
            self.rec.log("/paths/centre", rr.LineStrips2D(record.centre.traces[:1], colors=[255, 80, 80],
                                                           radii=rr.Radius.ui_points(3.0), labels=["centre"]))
        bcs = pop.behaviors[idx].reshape(len(idx), self.length, self.bc_dim)[:, :, :2]
        if self.bc_dim >= 2:
            self.rec.log("/behavior/population", rr.LineStrips2D(bcs, colors=colors, labels=labels,
                                                                 radii=rr.Radius.ui_points(1.0)))
            if record.archive is not None and len(record.archive):
                arch = record.archive[-self.archive_points:].reshape(-1, self.length, self.bc_dim)[:, -1, :2]
                self.rec.log("/behavior/archive", rr.Points2D(arch, colors=[160, 160, 160, 90],
                                                              radii=rr.Radius.ui_points(2.0)))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
