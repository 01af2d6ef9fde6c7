"""A row of widgets that scrolls sideways instead of widening the window (e.g. 24 gyros' "Show"
check boxes)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFrame, QLayout, QScrollArea, QStyle, QWidget


def scroll_row(layout: QLayout) -> QScrollArea:
    """``layout`` in a frameless area one row high that scrolls horizontally when it is too long."""
    inner = QWidget()
    inner.setLayout(layout)
    layout.setContentsMargins(0, 0, 0, 0)
    area = QScrollArea()
    area.setWidget(inner)
    area.setWidgetResizable(True)
    area.setFrameShape(QFrame.NoFrame)
    area.setVerticalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
    bar = area.style().pixelMetric(QStyle.PM_ScrollBarExtent)
    area.setFixedHeight(inner.sizeHint().height() + bar + 2)
    return area
