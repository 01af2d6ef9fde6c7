"""The curves of one live plot: the frames peak-decimated (:func:`peak_decimate`), then drawn by a
single graphics item, one path per gyro, one paint call.

A :class:`~pyqtgraph.PlotDataItem` per gyro costs, at every redraw, its own ``setData`` (copies,
signals, bounds of the data recomputed, a geometry change and an update each) and its own paint
(checks, pixel vectors). With 24 gyros that bookkeeping cost almost as much as the painting.
:class:`CurveBundle` takes the frames of all its gyros at once (clipped to the view by
:mod:`~vgyro_gui.gui.acquisition.live_plots`, then peak-decimated), knows its bounds from the same
numbers, and paints a path per gyro in one call with cosmetic one-pixel pens (on screen through
:class:`~vgyro_gui.gui.acquisition.curve_image.CurveImage`, which builds the paths only for what it
paints again),
without antialiasing (two points per pixel column: antialiasing would only blur the vertical
strokes). A gap in the frames (:func:`gap_connections`) breaks every curve there: no straight
line is drawn across frames that never came. Each gyro has a :class:`BundledCurve` handle for
the legend (its sample and its click-to-hide) and for the tests (:meth:`BundledCurve.getOriginalDataset`).

The bundle also draws its plot's vertical grid lines when told where (:meth:`CurveBundle.set_x_grid`):
the stacked plots above the bottom one share its time ticks, so they need no time axis of their own
(one axis laid out per scroll, not one per plot).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QLineF, QRectF
from PySide6.QtGui import QPainter, QPen

from vgyro_gui.gui.acquisition.curve_image import CurveImage, curve_paths


def peak_decimate(t: np.ndarray, rates: np.ndarray, bin_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``t`` (N,) and ``rates`` (N, k) reduced to the min and the max of each bin of time, for drawing.

    The bins are ``[j * bin_s, (j + 1) * bin_s)`` for whole ``j``: fixed in time, so a bin holds the
    same frames from one redraw to the next (no shimmer while scrolling), and all of the same
    width on screen (bins of a whole number of pixels, drawn that many pixels apart: bins of a
    whole number of frames, 14.6 frames a bin, would land 2 and 3 pixels apart in a beat pattern).

    Parameters
    ----------
    t : ndarray
        Times, s, increasing.
    rates : ndarray
        Rates (N, k), deg/s.
    bin_s : float
        The bin length, s (a whole number of pixels of the plot); nothing is reduced when the
        frames are fewer than two per bin on average (:func:`too_few_to_reduce`).

    Returns
    -------
    x, y : ndarray
        Two points per bin holding frames, (2 B,) and (2 B, k): the bin's start ``j * bin_s``, with
        its min then its max (drawn as a vertical stroke, as pyqtgraph's "peak" mode does).
    """
    if too_few_to_reduce(t, bin_s):
        return t, rates
    bins, _, low, high = peak_bins(t, rates, bin_s)
    return interleaved(bins, low, high, bin_s)


#: a step between two points drawn longer than this many frame intervals (or decimation bins, when
#: reduced) is a gap: the curve stops there instead of drawing a straight line over it. A frame
#: late by up to half an interval (device clocks, a sequence slot's rounding) is no gap; one frame
#: missing (two intervals) is.
GAP_STEPS = 1.5


def gap_connections(x: np.ndarray, step_s: float) -> np.ndarray | None:
    """For points at times ``x`` (s, increasing) that come every ``step_s`` seconds (the frame
    interval, or the decimation bin when reduced): int32 (M,), 0 at a point followed by a gap (more
    than :data:`GAP_STEPS` steps to the next point), else 1; None when there is no gap (the fast
    path of :func:`~.curve_image.curve_paths`)."""
    if len(x) < 2 or not step_s > 0:
        return None
    joined = np.diff(x) <= GAP_STEPS * step_s
    if joined.all():
        return None
    return np.append(joined, True).astype(np.int32)


def too_few_to_reduce(t: np.ndarray, bin_s: float) -> bool:
    """Whether the frames at times ``t`` (s) are fewer than two per bin of ``bin_s`` on average
    (then drawn as they are)."""
    n = len(t)
    return n < 2 or not bin_s > 0 or n <= 2 * (t[-1] - t[0]) / bin_s


def peak_bins(
    t: np.ndarray, rates: np.ndarray, bin_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The bins of :func:`peak_decimate` holding frames: their numbers ``j`` (B,), the index of each
    one's first frame in ``t`` (B,), and the min and the max of ``rates`` over each (B, k)."""
    bin_of = np.floor(t / bin_s)
    edges = np.concatenate([[0], np.flatnonzero(np.diff(bin_of)) + 1])
    low = np.minimum.reduceat(rates, edges, axis=0)
    high = np.maximum.reduceat(rates, edges, axis=0)
    return bin_of[edges].astype(np.int64), edges, low, high


def interleaved(
    bins: np.ndarray, low: np.ndarray, high: np.ndarray, bin_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """The points of :func:`peak_decimate` for bins numbered ``bins`` (B,) of ``bin_s`` seconds,
    with their min ``low`` and max ``high`` (B, k)."""
    y = np.empty((2 * len(bins), low.shape[1]))
    y[0::2], y[1::2] = low, high
    return np.repeat(bins * bin_s, 2), y


class BundledCurve:
    """One gyro's curve in a :class:`CurveBundle`: what a legend entry and a test need of it.

    Parameters
    ----------
    bundle : CurveBundle
        The item that draws it.
    index : int
        Its place in the bundle.
    """

    def __init__(self, bundle: CurveBundle, index: int) -> None:
        self._bundle = bundle
        self._index = index

    @property
    def opts(self) -> dict:
        """Its pen under ``"pen"`` (read by pyqtgraph's legend to draw the sample)."""
        return {"pen": self._bundle.pens[self._index]}

    def isVisible(self) -> bool:  # noqa: N802 (the name pyqtgraph's legend calls)
        """Whether it is drawn."""
        return self._bundle.visible[self._index]

    def setVisible(self, visible: bool) -> None:  # noqa: N802 (the name pyqtgraph's legend calls)
        """Draw it (True) or not (False): the legend's sample toggles this when clicked."""
        self._bundle.visible[self._index] = bool(visible)
        self._bundle.update()

    def getOriginalDataset(self) -> tuple[np.ndarray | None, np.ndarray | None]:  # noqa: N802 (as PlotDataItem)
        """The points last given to it: x (s) and y (deg/s); (None, None) before any."""
        x, y = self._bundle.data
        if x is None:
            return None, None
        return x, y[:, self._index]


class CurveBundle(pg.GraphicsObject):
    """The curves of one plot, all given and painted at once.

    Parameters
    ----------
    colours : sequence of str
        One colour per curve (``"#RRGGBB"``); each is drawn with a cosmetic pen one pixel wide.
    """

    def __init__(self, colours: Sequence[str]) -> None:
        super().__init__()
        self.pens = [pg.mkPen(colour, width=1) for colour in colours]
        self.visible = [True] * len(self.pens)
        self.curves = [BundledCurve(self, k) for k in range(len(self.pens))]
        self.data: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        self.connect: np.ndarray | None = None  # 0 where a point is not joined to the next (a gap)
        self._grid: list[tuple[QPen, list[QLineF]]] = []
        self._grid_key: tuple = ()
        self.image = CurveImage()  # the curves as drawn on screen last, in device pixels
        self._data_rect = QRectF()
        self._grid_rect = QRectF()
        self._bounds = QRectF()

    def set_data(self, x: np.ndarray, ys: np.ndarray, connect: np.ndarray | None = None) -> None:
        """Draw ``ys[:, k]`` (deg/s) against ``x`` (s) as curve ``k``; ``x`` (M,) increasing, finite;
        ``connect`` (M,) int32 from :func:`gap_connections` (0: no line from that point to the next),
        None: every point joined."""
        ys = np.ascontiguousarray(ys, dtype=float).reshape(len(x), len(self.pens))  # compared at the next
        self.data = (x, ys)
        self.connect = connect
        self._data_rect = QRectF()
        if ys.size:
            self._data_rect = _rect(float(x[0]), float(x[-1]), float(ys.min()), float(ys.max()))
        self._set_bounds()

    def set_x_grid(self, levels: Sequence[tuple[QPen, Sequence[float]]], y0: float, y1: float) -> None:
        """Vertical grid lines from ``y0`` to ``y1`` (deg/s): per level, its pen and its times (s).

        The same lines again (the ticks are fixed in time: they change every few seconds of
        scrolling, not at every redraw) are a no-op."""
        key = (tuple((pen.color().rgba(), tuple(xs)) for pen, xs in levels), y0, y1)
        if key == self._grid_key:
            return
        self._grid_key = key
        self._grid = [(pen, [QLineF(x, y0, x, y1) for x in xs]) for pen, xs in levels]
        xs = [x for _, values in levels for x in values]
        self._grid_rect = _rect(min(xs), max(xs), y0, y1) if xs else QRectF()
        self._set_bounds()

    def _set_bounds(self) -> None:
        bounds = self._data_rect.united(self._grid_rect)
        if bounds != self._bounds:
            self.prepareGeometryChange()
            self._bounds = bounds
        self.update()

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt's name)
        """The data's extent, in data coordinates (s, deg/s)."""
        return QRectF(self._bounds)

    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange=None) -> tuple:  # noqa: N802 (pyqtgraph's name)
        """The data's extent along x (``ax`` 0, s) or y (1, deg/s), for the plot's auto-range button
        (the grid lines left out); (None, None) without data."""
        rect = self._data_rect
        if rect.isNull():
            return None, None
        return (rect.left(), rect.right()) if ax == 0 else (rect.top(), rect.bottom())

    def paint(self, painter: QPainter, *args: object) -> None:
        """The grid lines, then every visible curve in order (the later ones over the earlier)."""
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, False)
        for pen, lines in self._grid:
            painter.setPen(pen)
            painter.drawLines(lines)
        x, ys = self.data
        box = self.getViewBox()
        view = box.viewRect() if isinstance(box, pg.ViewBox) else None
        if (
            x is not None
            and view is not None
            and self.image.draw(painter, view, self.pens, self.visible, x, ys, self.connect)
        ):
            return  # on screen: through the image of the curves, scrolled where it can be
        paths = curve_paths(x, ys, self.connect) if x is not None else []
        for pen, path, visible in zip(self.pens, paths, self.visible):
            if visible:
                painter.setPen(pen)
                painter.drawPath(path)


def _rect(x0: float, x1: float, y0: float, y1: float) -> QRectF:
    """The box from ``(x0, y0)`` to ``(x1, y1)``, widened a little where flat (an empty box is skipped)."""
    (x0, x1), (y0, y1) = _widened(*sorted((x0, x1))), _widened(*sorted((y0, y1)))
    return QRectF(x0, y0, x1 - x0, y1 - y0)


def _widened(low: float, high: float) -> tuple[float, float]:
    if high > low:
        return low, high
    pad = max(1e-9, 1e-6 * abs(low))
    return low - pad, high + pad
