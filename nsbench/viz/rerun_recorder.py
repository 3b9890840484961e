"""The trainer's Rerun callback. The trainer hands it plain arrays each generation.

rerun-sdk changes its API almost every minor release; this adapter, viz/bodies.py and
viz/plots.py (the only modules that import rerun) are written against 0.41 (pinned in
pyproject). Entity layout:
  /bodies/<gen>_<who>/...   the agent in 3-D: recorded generations' centre and best member,
                            side by side, on the `episode_step` and `generation` timelines
  /paths/<trace>/...        the population's display path (torso or pole tip) against time,
                            coloured by novelty (by return for ES), the centre highlighted
  /behavior/<dim>/...       each BC dimension against time: the centre and the archive, in the
                            coordinates novelty compares
  /metrics/<panel>/<name>   scalars: returns, novelty, reward pressure w, AE loss (a panel each)
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from matplotlib import colormaps

from nsbench.core.metrics import PANELS
from nsbench.viz import RECORDING_FILE
from nsbench.viz.bodies import BodiesLogger
from nsbench.viz.plots import MapPlot, TimePlot

log = logging.getLogger("nsbench")
LOGGED_GENERATIONS = 100  # every=auto
MAX_BC_PANELS = 3  # BC dimensions drawn against time (InvertedDoublePendulum's three)


def sanitize(text: str) -> str:
    """Rerun ids and entity names: keep letters, digits, '-', '_' and '.'; map the rest to '_'."""
    return re.sub(r"[^A-Za-z0-9_.\-]+", "_", text).strip("_") or "run"


def has_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


# the scalar views on the right, top to bottom (entity, title). Each view holds one scale: novelty's
# max runs to 100x its mean, w spans 0-1 and the AE's loss thousands. No legend: one drawn inside a
# plot covers its lines, so the returns' title names the colours
SERIES_COLORS = {"centre_return": [255, 80, 80], "pop_return_max": [40, 170, 150], "pop_return_mean": [120, 120, 220]}
SCALAR_VIEWS = (("/metrics/returns", "returns: centre policy (red), population max (green) and mean (blue)", None),
                ("/metrics/novelty/novelty_mean", "novelty, population mean", None),
                ("/metrics/novelty/novelty_max", "novelty, population max", None),
                ("/metrics/pressure", "reward pressure w", (0.0, 1.05)),  # w's whole range, however flat
                ("/metrics/loss", "AE loss, last minibatch", None))


def _scalar_view(entity: str, title: str, y_range) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=entity, name=title, plot_legend=rrb.PlotLegend(visible=False),
                              axis_y=rrb.ScalarAxis(range=y_range) if y_range else None)


def blueprint(plots=(), eye=None) -> rrb.Blueprint:
    """The 3-D view first (when there are bodies: eye is its camera), the against-time plots
    under it two to a row (each keeps 16:9, so wider cells draw them larger), the scalars on the right."""
    panels = [rrb.Spatial2DView(origin=path, name=title) for path, title in plots]
    left = []
    if eye is not None:
        left.append(rrb.Spatial3DView(origin="/bodies", eye_controls=eye,
                                      name="the agent: each recorded generation's centre, its best member in blue "
                                           "(timeline episode_step plays them)"))
    if panels:
        left.append(rrb.Grid(*panels, grid_columns=2))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*left, row_shares=[1, 1][: len(left)]) if left else rrb.Spatial2DView(origin="/paths"),
            rrb.Vertical(*(_scalar_view(*v) for v in SCALAR_VIEWS)),
            column_shares=[3, 2]),
        rrb.TimePanel(timeline="generation", state="collapsed", play_state="following"),
        collapse_panels=True)


def segment_name(resumed_at: int = 0) -> str:
    """recording.rrd, or for a run resumed at generation g, recording.from-g.rrd: the generations from
    g on, under the same recording id, so `make browse` (every *.rrd of a folder) shows the whole run
    and a resume never overwrites what the earlier pieces recorded."""
    return RECORDING_FILE if not resumed_at else RECORDING_FILE.replace(".rrd", f".from-{resumed_at}.rrd")


def _collect(step, failed: list) -> None:
    try:
        step()
    except Exception as exc:  # noqa: BLE001 -- whatever the sink raised is the reason the recording is incomplete
        failed.append(f"{type(exc).__name__}: {exc}")


def replay_generations(generations: int | None, count: int) -> list[int]:
    """`count` generations spread evenly over the run, the first and the last included."""
    if not count or not generations:
        return []
    return sorted({int(round(g)) for g in np.linspace(0, generations - 1, min(count, generations))})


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
    """A trainer callback that logs to one Rerun recording (and always to recording.rrd).

    scene (envs/scene.py), generations and bodies: replay `bodies` generations' episodes in 3-D
    (none without a scene); sample_times: seconds of the L samples; bc_labels, trace_labels:
    what each BC and trace coordinate is."""

    def __init__(self, mode: str, run_dir: Path, *, application_id: str, recording_id: str, bc_dim: int,
                 behavior_length: int, every: int | str = 1, max_paths: int = 30, archive_points: int = 100,
                 address: str | None = None, web_port: int = 9090, grpc_port: int = 9876, bind: str = "127.0.0.1",
                 bodies: int = 8, bodies_stride: int = 2, scene=None, generations: int | None = None,
                 sample_times=None, bc_labels=None, trace_labels=None, flush_seconds: float = 60.0,
                 resumed_at: int = 0):
        if every == "auto":  # about LOGGED_GENERATIONS generations drawn, whatever the run's length
            every = max(1, -(-int(generations or 1) // LOGGED_GENERATIONS))
        self.mode, self.every, self.max_paths, self.archive_points = mode, int(every), max_paths, archive_points
        self.bc_dim, self.length = bc_dim, behavior_length
        self.flush_seconds = float(flush_seconds)  # rerun.flush_seconds: close() waits no longer
        self.path = Path(run_dir) / segment_name(resumed_at)
        self.server = None
        # rows of ~2 s go into one chunk: a chunk per row per generation would be mostly overhead
        self.rec = rr.RecordingStream(application_id, recording_id=recording_id, batcher_config=rr.ChunkBatcherConfig(
            flush_tick=2.0, flush_num_bytes=8 << 20, flush_num_rows=100_000))
        times = np.arange(1, behavior_length + 1, dtype=np.float64) if sample_times is None else sample_times
        bc_labels = list(bc_labels or [f"BC dim {i}" for i in range(bc_dim)])[:MAX_BC_PANELS]
        self.traces = [TimePlot(self.rec, f"/paths/{sanitize(t.lower())}", t, times) for t in (trace_labels or ())]
        walls = scene.walls if scene is not None and trace_labels else []
        self.map = MapPlot(self.rec, "/paths/map", walls) if walls else None  # a maze: x-y over its walls
        self.behaviors = [TimePlot(self.rec, f"/behavior/{sanitize(t.lower())}", f"BC {t}", times) for t in bc_labels]
        replays = replay_generations(generations, bodies) if scene is not None else []
        self.bodies = BodiesLogger(self.rec, scene, replays, bodies_stride) if replays else None
        maps = [(self.map.path, "paths over the maze (from above)")] if self.map else []
        bp = blueprint(maps + [(p.path, p.title) for p in self.traces + self.behaviors],
                       eye=self.bodies.eye() if self.bodies else None)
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
        if self.bodies:
            self.bodies.start()
        if self.map:
            self.map.start()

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
                self.rec.log(f"/metrics/{panel}/{k}", rr.SeriesLines(names=[k], colors=SERIES_COLORS.get(k)),
                             static=True)

    def wants_qpos(self, g: int) -> bool:
        """Asked by the trainer: generation g's episodes are replayed in 3-D."""
        return self.bodies is not None and self.bodies.wanted(g)

    def on_generation(self, record) -> None:
        m = record.metrics
        g = record.generation
        self.rec.set_time("generation", sequence=g)
        for panel, names in PANELS.items():
            for k in names:
                if np.isfinite(m[k]):
                    self.rec.log(f"/metrics/{panel}/{k}", rr.Scalars(m[k]))
        if self.bodies is not None and record.population.qpos is not None and self.bodies.wanted(g):
            self._replay(record)
        if g % self.every:
            return
        pop = record.population
        colour_by = record.novelty if np.isfinite(m["novelty_mean"]) else pop.returns
        idx = np.arange(len(pop.returns))[: self.max_paths]
        colors = _colors(np.asarray(colour_by)[idx])
        traced = bool(self.traces) and np.isfinite(pop.traces).all()
        if traced:
            for d, plot in enumerate(self.traces):
                plot.log(pop.traces[idx, :, d], colors, record.centre.traces[0, :, d])
        arch = None  # the most recent archived behaviours, (k, L, d)
        if record.archive is not None and len(record.archive) and self.archive_points:
            arch = record.archive[-self.archive_points:].reshape(-1, self.length, self.bc_dim)
        if traced and self.map is not None:
            self.map.log(pop.traces[idx], colors, record.centre.traces[0], None if arch is None else arch[:, -1, :2])
        # BC panels: the centre and the archive (which holds this generation's members); the
        # members' own lines only where no trace panel shows them
        bcs = None if traced else pop.behaviors[idx].reshape(len(idx), self.length, self.bc_dim)
        centre = record.centre.behaviors[0].reshape(self.length, self.bc_dim)
        for d, plot in enumerate(self.behaviors):
            plot.log(None if bcs is None else bcs[:, :, d], colors, centre[:, d], None if arch is None else arch[:, :, d])

    def _replay(self, record) -> None:
        """The centre's episode and the best member's, as bodies in 3-D."""
        g, pop, centre = record.generation, record.population, record.centre
        best = int(np.nanargmax(pop.returns))
        self.bodies.log_episode(g, "centre", centre.qpos[0], int(centre.steps[0]),
                                f"gen {g}: {centre.returns[0]:.0f} (best {pop.returns[best]:.0f})")
        self.bodies.log_episode(g, "best", pop.qpos[best], int(pop.steps[best]))

    def close(self) -> str | None:
        """Flush and close the recording, waiting rerun.flush_seconds at most (a full disk once left the
        flush waiting forever). A failure is the recording's, not the run's: returns why the
        recording is incomplete, or None."""
        problem = None
        try:
            self.rec.flush(timeout_sec=self.flush_seconds)
        except Exception as exc:  # noqa: BLE001 -- rerun raises RuntimeError and others for a failed sink
            problem = f"{type(exc).__name__}: {exc}"
        failed = []
        # after a failed write the file sink's disconnect can wait forever: it gets a thread and a time limit
        closing = threading.Thread(target=lambda: _collect(self.rec.disconnect, failed), daemon=True)
        closing.start()
        closing.join(self.flush_seconds)
        if closing.is_alive():
            rr.unregister_shutdown()  # rerun's exit handler would wait on the same sink
            return problem or f"closing its file did not finish in {self.flush_seconds:g} s"
        return problem or (failed[0] if failed else None)
