"""The legend of an overlaid live plot: one graphics item, painted once into a pixmap.

pyqtgraph's ``LegendItem`` is a layout of two items per entry (a sample and a label holding a text
item): with six gyros to a plot and four plots, 76 items to compose at every redraw of the live
plots, 1.5 ms of a 24-gyro redraw, though nothing in them changes. :class:`LegendStrip` draws the
same strip itself: a colour sample and a name per gyro, in one row (two beyond eight gyros), on
a white ground that lets the curves show through a little, at the top left of its plot; Qt
caches the paint as one pixmap. A click on an entry hides its gyro (:meth:`BundledCurve.setVisible`)
or shows it again; a hidden gyro's entry is greyed out.
"""

from __future__ import annotations

from collections.abc import Sequence

import pyqtgraph as pg
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QFontMetricsF, QPainter

from vgyro_gui.gui.acquisition.curve_bundle import BundledCurve

FONT_PT = 7.0
SAMPLE_PX = 18.0  # the colour sample's length
PAD_PX = 3.0  # inside the strip, and between a sample and its name
GAP_PX = 10.0  # between entries
GROUND = QColor(255, 255, 255, 200)
TEXT = QColor(90, 90, 90)
HIDDEN = QColor(170, 170, 170)
#: up to this many entries in one row; more are laid out in two
ONE_ROW_MAX = 8


class LegendStrip(pg.GraphicsObject):
    """A legend for ``curves`` named ``names``, placed at ``offset`` (px) in its parent's top left.

    Parameters
    ----------
    curves : sequence of BundledCurve
        The curves, in the order of their entries.
    names : sequence of str
        Their names.
    """

    def __init__(
        self, curves: Sequence[BundledCurve], names: Sequence[str], offset: tuple[float, float] = (4.0, 2.0)
    ):
        super().__init__()
        self.curves = list(curves)
        self.names = list(names)
        self.font = QFont()
        self.font.setPointSizeF(FONT_PT)
        self._rects = self._layout(QFontMetricsF(self.font))
        self._bounds = QRectF()
        for rect in self._rects:
            self._bounds = self._bounds.united(rect)
        self._bounds.adjust(-PAD_PX, -PAD_PX, PAD_PX, PAD_PX)
        self._bounds.moveTopLeft(QPointF(0.0, 0.0))
        self._rects = [rect.translated(PAD_PX, PAD_PX) for rect in self._rects]
        self.setPos(*offset)
        self.setZValue(100)  # over the curves
        self.setCacheMode(self.CacheMode.DeviceCoordinateCache)

    def _layout(self, metrics: QFontMetricsF) -> list[QRectF]:
        """Each entry's box (sample and name), in rows, the columns as wide as their widest entry."""
        count = len(self.names)
        columns = count if count <= ONE_ROW_MAX else -(-count // 2)
        widths = [SAMPLE_PX + PAD_PX + metrics.horizontalAdvance(name) for name in self.names]
        column_widths = [max(widths[c::columns]) for c in range(columns)]
        height = metrics.height()
        rects = []
        for i in range(count):
            row, column = divmod(i, columns)
            x = sum(column_widths[:column]) + GAP_PX * column
            rects.append(QRectF(x, row * height, widths[i], height))
        return rects

    def entry_rect(self, index: int) -> QRectF:
        """Entry ``index``'s box, in the strip's coordinates (px)."""
        return QRectF(self._rects[index])

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt's name)
        """The strip, in its parent's pixels from its position."""
        return QRectF(self._bounds)

    def paint(self, painter: QPainter, *args: object) -> None:
        """The ground, then per entry its sample (in its curve's pen) and its name."""
        painter.fillRect(self._bounds, GROUND)
        painter.setFont(self.font)
        for curve, name, rect in zip(self.curves, self.names, self._rects):
            shown = curve.isVisible()
            middle = rect.center().y()
            if shown:
                painter.setPen(curve.opts["pen"])
                painter.drawLine(QLineF(rect.left(), middle, rect.left() + SAMPLE_PX, middle))
            painter.setPen(TEXT if shown else HIDDEN)
            text = QRectF(rect.left() + SAMPLE_PX + PAD_PX, rect.top(), rect.width(), rect.height())
            painter.drawText(text, Qt.AlignmentFlag.AlignLeft | Qt.AlignmentFlag.AlignVCenter, name)

    def mouseClickEvent(self, event) -> None:  # noqa: N802 (pyqtgraph's name)
        """A left click on an entry hides its gyro, or shows it again."""
        if event.button() != Qt.MouseButton.LeftButton:
            return
        for curve, rect in zip(self.curves, self._rects):
            if rect.contains(event.pos()):
                curve.setVisible(not curve.isVisible())
                self.update()
                event.accept()
                return
