"""What the Allan tab's drift plot marks besides the spikes: the motion stretches an analysis found
(``DataQuality.motion_list``, shaded) and the recording's operator markers (``workspace.markers``,
dashed lines with their labels).

The markers bound the analysed range: the "Between markers" choice takes the stretch between two of
them, and an edge of the range dragged onto a marker line snaps to it (:meth:`MarkerLines.snap`):
within :data:`SNAP_PX` screen pixels the hand cannot tell the edge from the line, so the range is
taken to mean the marker's own time, to the sample.
"""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtCore import Qt

#: shading of a motion stretch (RGBA): grey enough to read the curves through it
MOTION_BRUSH = (120, 120, 120, 70)
MARKER_COLOR = "#6a3d9a"
#: a range edge dropped this close to a marker line (screen pixels) lands on it: about the pointer's
#: hot spot and the 1.5 px line, closer than a drag is placed by eye
SNAP_PX = 8.0


def snapped(edges: tuple[float, float], times, tolerance: float) -> tuple[float, float]:
    """``edges`` (start, stop) [s] with each moved onto the nearest of ``times`` [s] within
    ``tolerance`` [s]; an edge stays where moving it would leave start >= stop."""
    lo, hi = edges
    moved = []
    for edge in (lo, hi):
        near = min(times, key=lambda t: abs(t - edge), default=None)
        moved.append(near if near is not None and abs(near - edge) <= tolerance else edge)
    if moved[0] >= moved[1]:  # both onto one marker: keep the edge that moved less
        keep = 0 if abs(moved[0] - lo) > abs(moved[1] - hi) else 1
        moved[keep] = edges[keep]
        if moved[0] >= moved[1]:
            return lo, hi
    return moved[0], moved[1]


def motion_note(stretches: list[dict], segment: str) -> str:
    """One line for the user about ``stretches`` (``DataQuality.motion_list``), "" when none."""
    if not stretches:
        return ""
    moving = sum(s["t_end_s"] - s["t_start_s"] for s in stretches)
    peak = max(s["peak_deg_s"] for s in stretches)
    count = len(stretches)
    what = (
        "left out (static stretches only)"
        if segment == "static"
        else "analysed as noise: choose 'static stretches only' to leave them out"
    )
    return (
        f"Motion: {count} stretch{'es' if count > 1 else ''} ({moving:.4g} s, shaded grey), "
        f"peak {peak:.4g} deg/s; {what}."
    )


class MotionShading:
    """Grey bands on ``plot`` over each motion stretch [s]."""

    def __init__(self, plot: pg.PlotWidget) -> None:
        self.plot = plot
        self.items: list[pg.LinearRegionItem] = []

    def show(self, stretches: list[dict]) -> None:
        """Shade each ``{t_start_s, t_end_s}`` of ``stretches`` (empty: clear)."""
        for item in self.items:
            self.plot.removeItem(item)
        self.items = []
        for s in stretches:
            item = pg.LinearRegionItem(
                (s["t_start_s"], s["t_end_s"]), movable=False, brush=MOTION_BRUSH, pen=pg.mkPen(None)
            )
            item.setZValue(5)  # under the range region (10) and the spike marks (20)
            item.setToolTip(
                f"motion {s['t_start_s']:.3f}-{s['t_end_s']:.3f} s, peak {s['peak_deg_s']:.4g} deg/s"
            )
            self.plot.addItem(item)
            self.items.append(item)


class MarkerLines:
    """A dashed vertical line with its label on ``plot`` at each operator marker."""

    def __init__(self, plot: pg.PlotWidget) -> None:
        self.plot = plot
        self.items: list[pg.InfiniteLine] = []
        self.times: tuple[float, ...] = ()

    def snap(self, edges: tuple[float, float]) -> tuple[float, float]:
        """``edges`` (start, stop) [s] with each within :data:`SNAP_PX` pixels of a marker line on it."""
        if not self.times:
            return edges
        per_px = self.plot.getViewBox().viewPixelSize()[0]  # s per screen pixel at the current zoom
        return snapped(edges, self.times, SNAP_PX * per_px)

    def show(self, markers) -> None:
        """Draw ``markers`` (``workspace.markers.Marker``; empty: clear)."""
        for item in self.items:
            self.plot.removeItem(item)
        self.items = []
        self.times = tuple(m.t_s for m in markers)
        pen = pg.mkPen(MARKER_COLOR, width=1.5, style=Qt.DashLine)
        for m in markers:
            line = pg.InfiniteLine(
                m.t_s,
                angle=90,
                movable=False,
                pen=pen,
                label=m.label or None,
                labelOpts={"position": 0.9, "color": MARKER_COLOR, "anchors": [(0, 0), (0, 0)]},
            )
            line.setZValue(15)
            self.plot.addItem(line)
            self.items.append(line)
