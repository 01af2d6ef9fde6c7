"""A live plot's curves as an image in device pixels, scrolled instead of painted again.

Painting 24 noisy curves is two thirds of a 24-gyro redraw (8 of 12 ms: every pixel of their
bands, at every redraw), yet while the plots follow the live data a redraw only moves the
picture left by a whole number of bins (the view's right edge sits on the bins' grid, see
:mod:`~vgyro_gui.gui.acquisition.live_plots`) and adds a bin or two at the right. So
:class:`CurveImage` keeps the curves drawn into an image of the plot's pixels. When the view moved
only sideways, by a whole number of pixels, with the same points up to some point, it shifts
the image and paints again only the columns from the first changed segment on: every segment
that reaches them is drawn, unclipped, into a scratch image, and those columns are copied over.
A line is rasterised the same wherever it is moved by whole pixels, and each column then holds
what a painting of all the curves would hold there, pixel for pixel
(``tests/gui/test_curve_image.py`` compares the two over a minute of scrolling).

The image reaches :data:`MARGIN_PX` beyond the view on the left, so that the lines entering the
view from the left are drawn whole, not clipped at its edge: a clipped line is rasterised from
its clipped end, and would differ by a pixel from the same line drawn before the scroll. Any
other change (a zoom, the y range, a resize, a curve hidden) paints the whole image again. A gap
in view (a break in the curves: frames lost) scrolls as the rest does; until round 10 it had every
redraw painted whole (20-27 ms of CPU for 24 gyros at 1 kHz instead of 8, just when a loaded
machine was losing frames), for a difference the test had made itself (its stream stepped back in
time after each gap; the reader's times only increase, as
:meth:`~.curve_bundle.CurveBundle.set_data` requires). A
painter that does not paint pixels (an SVG export, a printer) or does at a device pixel ratio
other than 1 gets the curves drawn directly.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRect, QRectF
from PySide6.QtGui import QImage, QPainter, QPainterPath, QPen, QPixmap, QTransform
from PySide6.QtWidgets import QWidget

MARGIN_PX = 8
#: the new columns of a scroll with up to this many points are drawn from paths built point by point
SHORT_PATH = 32
#: a curve of at most this many runs of joined points is made run by run (:func:`curve_paths`;
#: ~14 runs of 24 curves cost what pyqtgraph's form for gaps costs)
RUNS_MAX = 12
_SCROLL_TOLERANCE_PX = 1e-6


class CurveImage:
    """The last picture of a bundle's curves, and what it was drawn from."""

    def __init__(self) -> None:
        self.reset()
        self.full_paints = 0  # whole images painted (the others were scrolled)

    def reset(self) -> None:
        """Paint the whole image at the next :meth:`draw`."""
        self._image: QImage | None = None
        self._key: tuple | None = None
        self._scales = (math.nan,) * 3  # the transform's x and y scales and its y offset
        self._dx = 0.0
        self._x = np.empty(0)
        self._ys = np.empty((0, 0))

    def draw(
        self,
        painter: QPainter,
        view: QRectF,
        pens: Sequence[QPen],
        visible: Sequence[bool],
        x: np.ndarray,
        ys: np.ndarray,
        connect: np.ndarray | None = None,
    ) -> bool:
        """Draw the curves of the points ``x`` (M,), ``ys`` (M, k) through the image of the
        plot's ``view`` (its data rectangle, s and deg/s: the image is of that, whatever part of the
        screen is painted now);
        False when ``painter`` does not paint pixels at a device pixel ratio of 1 (an SVG export, a
        printer: the caller then draws them itself). ``connect`` (M,) int32: 0 where the line from a
        point to the next is left out (a gap, :func:`~.curve_bundle.gap_connections`); None: all joined."""
        device = painter.device()
        transform = painter.deviceTransform()
        if (
            not isinstance(device, QWidget | QImage | QPixmap)  # raster: not an SVG or a printer
            or device.devicePixelRatioF() != 1.0
            or not transform.isAffine()
            or transform.m12() != 0.0
            or transform.m21() != 0.0
        ):
            return False
        shown = transform.mapRect(view)  # device pixels: whole ones, give or take the rounding
        area = QRect(
            round(shown.left()) - MARGIN_PX,
            round(shown.top()),
            round(shown.width()) + MARGIN_PX,
            round(shown.height()),
        )
        if area.isEmpty():
            return True
        key = (area.getRect(), tuple(visible))
        scales = (transform.m11(), transform.m22(), transform.dy())
        moved = self._dx - transform.dx()  # device pixels the curves moved left since the last image
        whole = round(moved)
        if (
            self._image is None
            or key != self._key
            or not _same(scales, self._scales)  # the same scales and y place
            or abs(moved - whole) > _SCROLL_TOLERANCE_PX
            or not 0 <= whole < area.width()
            or not self._scroll(whole, x, ys, connect, transform, area, pens, visible)
        ):
            self._image = QImage(area.size(), QImage.Format.Format_ARGB32_Premultiplied)
            _paint(self._image, pens, visible, curve_paths(x, ys, connect), _to_image(transform, area))
            self.full_paints += 1
        self._key, self._scales, self._dx, self._x, self._ys = key, scales, transform.dx(), x, ys
        painter.save()
        painter.resetTransform()
        rest = painter.deviceTransform()  # what is left: where a widget painted into a parent's image sits
        painter.drawImage(QPointF(area.left() - rest.dx(), area.top() - rest.dy()), self._image)
        painter.restore()
        return True

    def _scroll(
        self,
        whole: int,
        x: np.ndarray,
        ys: np.ndarray,
        connect: np.ndarray | None,
        transform: QTransform,
        area: QRect,
        pens: Sequence[QPen],
        visible: Sequence[bool],
    ) -> bool:
        """Shift the image ``whole`` pixels left and paint again the columns from the first changed
        segment on; False when too much changed for that (then the whole image is painted)."""
        changed = _first_change(self._x, self._ys, x, ys)
        if changed < 1:
            return False
        to_image = _to_image(transform, area)
        columns = x * to_image.m11() + to_image.dx()
        width = area.width()
        start = min(width - whole, max(MARGIN_PX, math.floor(columns[changed - 1]) - 1))
        if start <= MARGIN_PX:  # the change reaches the view's left edge: paint it all
            return False
        pixels = _pixels(self._image)
        if whole:  # every row left by `whole` pixels: one move of the buffer (ARGB32 rows have no padding;
            # each row's last `whole` pixels, from the next row's start, are painted again below)
            ctypes.memmove(pixels.ctypes.data, pixels.ctypes.data + 4 * whole, pixels.nbytes - 4 * whole)
        # every segment with a pixel from column `start` on, drawn whole into a scratch strip from
        # two pixels before the first segment's start (moved by whole pixels: drawn the same)
        first = max(0, int(np.searchsorted(columns, start - 2)) - 1)
        left = max(0, min(start, math.floor(columns[first]) - 2))
        if connect is None and len(x) - first <= SHORT_PATH:
            tails = _short_paths(x[first:], ys[first:])
        else:
            tails = curve_paths(x[first:], ys[first:], None if connect is None else connect[first:])
        strip = QImage(width - left, area.height(), QImage.Format.Format_ARGB32_Premultiplied)
        _paint(strip, pens, visible, tails, to_image * QTransform.fromTranslate(-left, 0.0))
        pixels[:, start:] = _pixels(strip)[:, start - left :]
        return True


def _short_paths(x: np.ndarray, ys: np.ndarray) -> list[QPainterPath]:
    """:func:`curve_paths` of a few points, all joined, built point by point: the same path (a move
    to the first point, a line to each next one, as ``addPolygon`` makes it), without pyqtgraph's
    array set-up, which costs more than the few points of a scroll's new columns (24 of them a redraw)."""
    paths = []
    xs = x.tolist()
    for y in ys.T.tolist():
        path = QPainterPath(QPointF(xs[0], y[0]))
        for px, py in zip(xs[1:], y[1:]):
            path.lineTo(px, py)
        paths.append(path)
    return paths


def _same(values: tuple[float, ...], old: tuple[float, ...]) -> bool:
    """Whether ``values`` equal ``old`` to 1e-12 of each (NaN equals nothing): plain floats, as
    ``np.allclose(values, old, rtol=1e-12, atol=0)`` but without its 0.1 ms a call, four a redraw."""
    return all(abs(a - b) <= 1e-12 * abs(b) for a, b in zip(values, old))


def curve_paths(x: np.ndarray, ys: np.ndarray, connect: np.ndarray | None = None) -> list[QPainterPath]:
    """One path per column of ``ys`` (M, k) against ``x`` (M,), as the bundle draws its curves (the
    points finite: no check); ``connect`` (M,) int32, 0 where a point is not joined to the next (a
    gap), None where all are.

    With up to :data:`RUNS_MAX` runs of joined points, each run is made as if there were no gap and
    added to the curve's path (the same elements, so the same pixels, as pyqtgraph's form for gaps,
    a path read from a binary stream, which took 5 ms for 24 curves of 1,200 points against 1.4 ms
    for four runs); with more runs, that form."""
    if connect is None:
        return [pg.arrayToQPath(x, y, connect="all", finiteCheck=False) for y in ys.T]
    stops = (np.flatnonzero(connect[:-1] == 0) + 1).tolist()  # a run ends after a point not joined on
    if len(stops) >= RUNS_MAX:
        return [pg.arrayToQPath(x, y, connect=connect, finiteCheck=False) for y in ys.T]
    runs = [(a, b) for a, b in zip([0, *stops], [*stops, len(x)]) if b - a > 1]  # a point alone: no line
    paths = []
    for y in ys.T:
        path = QPainterPath()
        for a, b in runs:
            path.addPath(pg.arrayToQPath(x[a:b], y[a:b], connect="all", finiteCheck=False))
        paths.append(path)
    return paths


def _first_change(old_x: np.ndarray, old_ys: np.ndarray, x: np.ndarray, ys: np.ndarray) -> int:
    """The index in ``x`` of the first point not among the old points in the same place (the old
    ones may start earlier: the view scrolled); 0 when the first is already new."""
    if not len(x) or not len(old_x) or old_ys.shape[1:] != ys.shape[1:]:
        return 0
    offset = int(np.searchsorted(old_x, x[0]))
    common = min(len(x), len(old_x) - offset)
    if common <= 0:
        return 0
    k = ys.shape[1]
    differ_x = np.flatnonzero(old_x[offset : offset + common] != x[:common])
    differ_y = np.flatnonzero(old_ys[offset : offset + common].ravel() != ys[:common].ravel())  # row-major
    return min([common, *differ_x[:1].tolist(), *(differ_y[:1] // k).tolist()])


def _to_image(transform: QTransform, area: QRect) -> QTransform:
    """The bundle's coordinates (s, deg/s) to the image's pixels, the curves moved right by half a
    pixel (less the view's rounding, 1e-13 px).

    The bins are a whole number of pixels apart and the view ends on a bin, so without this they
    would lie on the pixels' edges, give or take that rounding, where an aliased line's pixel is
    decided by it: the same line would be drawn a pixel to one side before a scroll and to the
    other after it. On the pixels' centres it is drawn the same wherever it is moved."""
    x_offset = round(transform.dx() - area.left()) + 0.5
    return QTransform(transform.m11(), 0.0, 0.0, transform.m22(), x_offset, transform.dy() - area.top())


def _paint(
    image: QImage,
    pens: Sequence[QPen],
    visible: Sequence[bool],
    paths: Sequence[QPainterPath],
    transform: QTransform,
) -> None:
    """``image`` cleared, then each visible path in its pen, in order, as the bundle paints them."""
    image.fill(0)
    painter = QPainter(image)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing, False)
    painter.setTransform(transform)
    for pen, path, shown in zip(pens, paths, visible):
        if shown:
            painter.setPen(pen)
            painter.drawPath(path)
    painter.end()


def _pixels(image: QImage) -> np.ndarray:
    """The pixels of an ARGB32 ``image`` as a writable (height, width) uint32 array (a view)."""
    rows = np.frombuffer(image.bits(), np.uint32).reshape(image.height(), image.bytesPerLine() // 4)
    return rows[:, : image.width()]
