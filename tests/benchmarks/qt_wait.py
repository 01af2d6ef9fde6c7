"""Waiting in a benchmark of the window as the application waits: in Qt's event loop, without the GIL.

``QTest.qWait`` (PySide6 6.12.1) holds the GIL through its sleeps: a Python thread beside it ran 10x
fewer steps than beside an event loop for the same second (measured: 77,000-91,000 against 923,000-
1,069,000 numpy additions in 1 s, ``QT_QPA_PLATFORM=offscreen``). A benchmark that waited with it starved
the window's reader, recorder and workers while it waited, and then measured their catch-up as the
redraw's wall time. ``app.exec()``, the user's event loop, lets the GIL go while idle; so does this.
"""

from __future__ import annotations

from PySide6.QtCore import QEventLoop, QTimer


def wait_ms(ms: int) -> None:
    """Process the events of the application for ``ms`` milliseconds in an event loop of its own."""
    loop = QEventLoop()
    QTimer.singleShot(max(0, int(ms)), loop.quit)
    loop.exec()
