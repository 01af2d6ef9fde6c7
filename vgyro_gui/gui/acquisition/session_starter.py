"""A live session started off the GUI thread: connecting never freezes the window.

:meth:`~vgyro_gui.acquisition.live_session.LiveSession.start` on a real port waits for the process
that drains it (:mod:`~vgyro_gui.acquisition.port_drain`: ``spawn`` starts a new interpreter) to
open the port and say so: 0.2 s on a quiet machine, up to 2 s on a loaded one (round 11 measured
0.16-1.7 s), during which a window that waited on its GUI thread repainted nothing and answered no
click. :class:`SessionStarter` runs that start on a thread of its own and hands the outcome back to
the GUI thread (a queued signal), one start at a time; the tab shows "CONNECTING..." meanwhile.
"""

from __future__ import annotations

import threading
from typing import Any

from PySide6.QtCore import QEventLoop, QObject, Signal

from vgyro_gui.acquisition.live_session import LiveSession


class SessionStarter(QObject):
    """Starts one :class:`LiveSession` at a time on a thread of its own.

    Signals
    -------
    done(object, object, object)
        On the GUI thread, once the start returned: the session, the recorder it was started with
        (or None), and None when it runs, else the exception its start raised (the session then has
        nothing running).
    """

    done = Signal(object, object, object)
    _returned = Signal()  # from the starting thread: the outcome is in

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._pending: tuple[LiveSession, Any] | None = None
        self._outcome: BaseException | None = None
        self._thread: threading.Thread | None = None
        self._waiting: list[QEventLoop] = []  # the loops of :meth:`wait` (nested ones too)
        self._returned.connect(self._hand_over)

    @property
    def busy(self) -> bool:
        """True from :meth:`start` until ``done`` was emitted (or :meth:`take_over` took the session)."""
        return self._pending is not None

    def start(self, session: LiveSession, recorder: Any = None) -> None:
        """Start ``session`` (frames to ``recorder`` from the first) off the GUI thread; ``done`` follows."""
        if self.busy:
            raise RuntimeError("SessionStarter.start() while a session is being started")
        self._pending, self._outcome = (session, recorder), None
        self._thread = threading.Thread(target=self._run, args=(session, recorder), name="vgyro connect")
        self._thread.daemon = True  # never holds the program open: a stuck start is the child's timeout's
        self._thread.start()

    def _run(self, session: LiveSession, recorder: Any) -> None:
        try:
            session.start(recorder)
        except BaseException as exc:  # noqa: BLE001 (every outcome goes to the GUI thread, raised there if unexpected)
            self._outcome = exc
        try:
            self._returned.emit()
        except RuntimeError:
            pass  # the starter's Qt object is gone (the window closed): take_over had the session

    def _hand_over(self) -> None:
        if self._pending is None:
            return  # taken over by take_over meanwhile
        (session, recorder), self._pending = self._pending, None
        self.done.emit(session, recorder, self._outcome)
        self._wake()

    def wait(self) -> None:
        """Return once the start in progress is done (``done`` emitted, or :meth:`take_over` took it),
        running the window's event loop meanwhile (it repaints, its timers run; asleep between events:
        a loop of ``processEvents`` spun a core, and the child it waited for started twice as slowly);
        at once when none is."""
        loop = QEventLoop()
        self._waiting.append(loop)
        try:
            while self.busy:
                loop.exec()
        finally:
            self._waiting.remove(loop)

    def _wake(self) -> None:
        for loop in self._waiting:
            loop.quit()

    def take_over(self) -> tuple[LiveSession, Any, BaseException | None] | None:
        """The window is closing: wait for the start in progress on its thread (no events processed),
        and return it (session, recorder, outcome) instead of emitting ``done``; None when none is."""
        if self._pending is None:
            return None
        if self._thread is not None:
            self._thread.join()
        (session, recorder), self._pending = self._pending, None
        self._wake()
        return session, recorder, self._outcome
