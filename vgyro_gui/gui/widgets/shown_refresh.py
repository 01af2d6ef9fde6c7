"""A widget's redraw run when it can be seen: at once if it shows, else when it is next shown.

A live analysis of 24 gyros arrives every few seconds; the Allan tab's comparison page and array summary
redrew on each one while the operator watched the Acquisition tab, on the GUI thread the live plots
need (a third of its work on each live analysis, ``bench_live_hour.py`` under py-spy). A widget outside any
shown window (an export, a test that never shows it) redraws at once, as before.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QEvent, QObject
from PySide6.QtWidgets import QWidget


class ShownRefresh(QObject):
    """Call it (with any arguments, which are ignored) to run ``refresh()`` now when ``widget`` is visible
    or its window is not, else once on ``widget``'s next show (however many calls came meanwhile)."""

    def __init__(self, widget: QWidget, refresh: Callable[[], None]) -> None:
        super().__init__(widget)
        self._widget = widget
        self._refresh = refresh
        self.due = False  # a refresh waits for the next show
        widget.installEventFilter(self)

    def __call__(self, *_args: object) -> None:
        if self._widget.isVisible() or not self._widget.window().isVisible():
            self.due = False
            self._refresh()
        else:
            self.due = True

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 - Qt API
        if watched is self._widget and event.type() == QEvent.Type.Show and self.due:
            self.due = False
            self._refresh()
        return False
