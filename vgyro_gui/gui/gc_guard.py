"""Keep Python's cyclic garbage collector on the GUI thread.

A collection may run in whichever thread happens to allocate, for example a worker computing a
filter. If it frees Qt widgets there (a closed window's Python wrappers in a reference cycle), their
destructors run off the GUI thread and can deadlock Qt. The application therefore turns automatic
collection off and collects from a timer on the GUI thread, with the interpreter's own thresholds.
"""

from __future__ import annotations

import gc

from PySide6.QtCore import QObject, QTimer

#: how often the GUI thread collects (ms)
COLLECT_INTERVAL_MS = 500


class GuiThreadCollector(QObject):
    """Disables automatic garbage collection and collects from a GUI-thread timer instead."""

    def __init__(self, parent: QObject, interval_ms: int = COLLECT_INTERVAL_MS) -> None:
        super().__init__(parent)
        self._thresholds = gc.get_threshold()
        self._timer = QTimer(self)
        self._timer.timeout.connect(self.collect)
        self._timer.start(interval_ms)

    def collect(self) -> None:
        """Collect the generations whose allocation counts passed their thresholds."""
        counts = gc.get_count()
        for generation in (2, 1, 0):
            if counts[generation] > self._thresholds[generation]:
                gc.collect(generation)
                return


def install(app: QObject) -> GuiThreadCollector:
    """Turn automatic collection off and collect on ``app``'s thread (one collector per app)."""
    gc.disable()
    existing = app.findChild(GuiThreadCollector)
    return existing if existing is not None else GuiThreadCollector(app)
