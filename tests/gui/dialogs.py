"""Answering a real modal dialog from a test: :func:`when_shown` acts on it once it is open."""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication, QDialog


def when_shown(kind: type[QDialog], act: Callable[[QDialog], None]) -> None:
    """Call ``act(dialog)`` as soon as a modal dialog of type ``kind`` is up (polling every 50 ms)."""

    def poll() -> None:
        # among every window shown, not only the active modal one: another dialog (an error from a
        # background job) may have opened on top of it, and the dialog waited for would then never come
        shown = [w for w in QApplication.topLevelWidgets() if isinstance(w, kind) and w.isVisible()]
        if shown:
            act(shown[-1])
        else:
            QTimer.singleShot(50, poll)

    QTimer.singleShot(50, poll)
