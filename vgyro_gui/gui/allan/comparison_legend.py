"""The comparison's legend: one entry per recording (its colour) and one per gyro column (its dash).

With 8 recordings x 3 gyros a legend of every curve would hold 24 entries over the plot; this one,
under the plot, holds 11: recording ``k`` in :func:`~vgyro_gui.core.palette.gyro_colour` ``k``, gyro
column ``j`` in the report's dash ``io.report_plot.DASHES[j]`` (:func:`dash_of`, so the tab and the
printed report draw the same lines). Long file names are shortened in the middle to the width they
get (:class:`ElidedLabel`; the tooltip has the whole name), so the legend never widens the tab past
a 1024 px screen.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QPainter, QPen, QPixmap
from PySide6.QtWidgets import QGridLayout, QHBoxLayout, QLabel, QSizePolicy, QWidget

from vgyro_gui.core.palette import gyro_colour
from vgyro_gui.io.report_plot import DASHES

#: the legend's columns (8 recordings in two rows at 1024 px)
LEGEND_COLUMNS = 4


def dash_of(column: int) -> tuple[float, ...] | None:
    """Gyro column ``column``'s dash pattern as Qt takes it (the report's SVG pattern; None: solid)."""
    pattern = DASHES[column % len(DASHES)]
    return tuple(float(x) for x in pattern.split()) if pattern else None


def swatch(colour: str, dash: tuple[float, ...] | None, width: int = 34, height: int = 12) -> QPixmap:
    """A short sample line for the legend."""
    pixmap = QPixmap(width, height)
    pixmap.fill(Qt.transparent)
    pen = QPen(QColor(colour), 2.0)
    if dash is not None:
        pen.setDashPattern(list(dash))
    painter = QPainter(pixmap)
    painter.setPen(pen)
    painter.drawLine(1, height // 2, width - 1, height // 2)
    painter.end()
    return pixmap


class ElidedLabel(QLabel):
    """A one-line label that shortens its text with "…" to the width it gets (a legend of long file
    names never widens the tab past a small screen)."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)
        self.setMinimumWidth(self.fontMetrics().horizontalAdvance("imu1…"))

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        painter = QPainter(self)
        text = self.fontMetrics().elidedText(self.text(), Qt.ElideMiddle, self.width())
        painter.drawText(self.rect(), Qt.AlignLeft | Qt.AlignVCenter, text)
        painter.end()


class ComparisonLegend(QWidget):
    """The overlay's legend: each recording's colour, then each gyro column's dash."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.grid = QGridLayout(self)
        self.grid.setContentsMargins(4, 0, 4, 0)
        self.grid.setHorizontalSpacing(14)
        self.grid.setVerticalSpacing(1)
        self.entries: list[str] = []

    def show_entries(self, recordings: list[str], gyros: list[str]) -> None:
        """One entry per recording (solid, its colour) and one per gyro column (grey, its dash)."""
        while self.grid.count():
            self.grid.takeAt(0).widget().deleteLater()
        entries = [(name, gyro_colour(k), None) for k, name in enumerate(recordings)]
        entries += [(name, "#555555", dash_of(j)) for j, name in enumerate(gyros)]
        self.entries = [name for name, _, _ in entries]
        for n, (name, colour, dash) in enumerate(entries):
            label = ElidedLabel(name)
            label.setToolTip(name)
            icon = QLabel()
            icon.setPixmap(swatch(colour, dash))
            row = QWidget()
            line = QHBoxLayout(row)
            line.setContentsMargins(0, 0, 0, 0)
            line.addWidget(icon)
            line.addWidget(label, 1)
            place = n if n < len(recordings) else n + (-len(recordings)) % LEGEND_COLUMNS
            self.grid.addWidget(row, place // LEGEND_COLUMNS, place % LEGEND_COLUMNS)
