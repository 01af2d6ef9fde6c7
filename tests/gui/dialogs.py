"""Answering a real modal dialog from a test: :func:`when_shown` acts on it once it is open."""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication, QDialog


def when_shown(kind: type[QDialog], act: Callable[[QDialog], None]) -> None:
    """Call ``act(dialog)`` as soon as a modal dialog of type ``kind`` is up (polling every 50 ms)."""

    def poll() -> None:
        dialog = QApplication.activeModalWidget()
        if isinstance(dialog, kind):
            act(dialog)
        else:
            QTimer.singleShot(50, poll)

    QTimer.singleShot(50, poll)
