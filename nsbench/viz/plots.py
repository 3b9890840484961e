"""A quantity against time as a line plot in a Rerun Spatial2DView.

A 2-D view keeps equal aspect, so a path drawn in its own units is a flat line (a HalfCheetah's
x spans 30 m, its z 0.1 m). Here time maps to WIDTH units over the episode and the values to
HEIGHT units over the panel's range, and the axes carry their numbers as labels.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

WIDTH, HEIGHT = 16.0, 9.0
AXIS = [120, 120, 120]
CENTRE = [255, 80, 80]
ARCHIVE = [170, 170, 170, 110]


def nice_range(lo: float, hi: float) -> tuple[float, float]:
    """[lo, hi] widened by a quarter of its span on each side (a constant a little either way), so
    that the range grows in few steps over a run."""
    span = hi - lo
    if span < 1e-9:
        span = max(1e-3 * max(abs(lo), abs(hi)), 1e-6) * 4
    return lo - span / 4, hi + span / 4


def finite_range(*arrays) -> tuple[float, float] | None:
    vals = np.concatenate([np.ravel(a) for a in arrays if a is not None and np.size(a)])
    vals = vals[np.isfinite(vals)]
    return (float(vals.min()), float(vals.max())) if len(vals) else None


class TimePlot:
    """One panel under `path`: population lines coloured by novelty (or return), the centre
    highlighted, the archive as faded points, all in the same coordinates. The value range only
    grows (generations stay comparable) and the axes are logged again only when it does."""

    ARCHIVE_SAMPLES = 10  # points drawn per archived behaviour

    def __init__(self, rec, path: str, title: str, times: np.ndarray):
        self.rec, self.path, self.title = rec, path, title
        self.times = np.asarray(times, dtype=np.float64)
        self.x = WIDTH * self.times / self.times[-1]
        self.range = None
        self.archive_at = np.unique(np.linspace(0, len(self.times) - 1, self.ARCHIVE_SAMPLES).round().astype(int))

    def _y(self, values):
        lo, hi = self.range
        return HEIGHT * (hi - np.asarray(values, dtype=np.float64)) / (hi - lo)  # image y points down

    def _strips(self, values, x=None) -> np.ndarray:
        v = np.atleast_2d(values)
        x = self.x if x is None else x
        return np.stack([np.broadcast_to(x, v.shape), self._y(v)], axis=-1).astype(np.float32)

    def log(self, population, colors, centre, archive=None) -> None:
        """population: (n, L) or None; centre: (L,); archive: (k, L) or None."""
        seen = finite_range(population, centre, archive)
        if seen is not None and (self.range is None or seen[0] < self.range[0] or seen[1] > self.range[1]):
            self.range = nice_range(*(seen if self.range is None else
                                      (min(seen[0], self.range[0]), max(seen[1], self.range[1]))))
            self._axes()
        if self.range is None:
            return
        if population is not None:
            self.rec.log(f"{self.path}/population", rr.LineStrips2D(self._strips(population), colors=colors,
                                                                    radii=rr.Radius.ui_points(1.0)))
        self.rec.log(f"{self.path}/centre", rr.LineStrips2D(self._strips(centre), colors=[CENTRE],
                                                            radii=rr.Radius.ui_points(3.0), labels=["centre"]))
        if archive is not None and len(archive):
            pts = self._strips(np.asarray(archive)[:, self.archive_at], self.x[self.archive_at]).reshape(-1, 2)
            self.rec.log(f"{self.path}/archive", rr.Points2D(pts, colors=[ARCHIVE], radii=rr.Radius.ui_points(1.5)))

    def _axes(self) -> None:
        lo, hi = self.range
        frame = [[[0, 0], [0, HEIGHT], [WIDTH, HEIGHT]]]
        if lo < 0 < hi:  # the zero line
            frame.append([[0, self._y(0.0)], [WIDTH, self._y(0.0)]])
        self.rec.log(f"{self.path}/axes", rr.LineStrips2D(frame, colors=[AXIS], radii=rr.Radius.ui_points(0.75)))
        ticks = [[0, 0], [0, HEIGHT], [WIDTH, HEIGHT]] + ([[0, self._y(0.0)]] if lo < 0 < hi else [])
        text = [f"{hi:.3g}", f"{lo:.3g}", f"{self.times[-1]:.3g} s"] + (["0"] if lo < 0 < hi else [])
        self.rec.log(f"{self.path}/ticks", rr.Points2D(ticks, labels=text, colors=[AXIS], show_labels=True,
                                                        radii=rr.Radius.ui_points(0.5)))


class MapPlot:
    """Paths seen from above at equal aspect, over the walls of a maze (the scene's world boxes):
    the population coloured as in the other panels, the centre in red, the archive's end points."""

    def __init__(self, rec, path: str, walls):
        self.rec, self.path = rec, path
        self.walls = walls

    def start(self) -> None:
        mins = [[g.pos[0] - g.size[0], -(g.pos[1] + g.size[1])] for g in self.walls]  # image y points down
        sizes = [[2 * g.size[0], 2 * g.size[1]] for g in self.walls]
        self.rec.log(f"{self.path}/walls", rr.Boxes2D(mins=mins, sizes=sizes, colors=[AXIS]), static=True)

    @staticmethod
    def _flip(xy) -> np.ndarray:
        out = np.array(xy, dtype=np.float32)
        out[..., 1] *= -1
        return out

    def log(self, population, colors, centre, archive_end=None) -> None:
        """population: (n, L, 2) x-y paths; centre: (L, 2); archive_end: (k, 2) or None."""
        self.rec.log(f"{self.path}/population", rr.LineStrips2D(self._flip(population), colors=colors,
                                                                radii=rr.Radius.ui_points(1.0)))
        self.rec.log(f"{self.path}/centre", rr.LineStrips2D(self._flip(centre[None]), colors=[CENTRE],
                                                            radii=rr.Radius.ui_points(3.0), labels=["centre"]))
        if archive_end is not None and len(archive_end):
            self.rec.log(f"{self.path}/archive", rr.Points2D(self._flip(archive_end), colors=[ARCHIVE],
                                                             radii=rr.Radius.ui_points(2.0)))
