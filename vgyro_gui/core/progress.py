"""Progress reporting and cancellation for long computations.

Long core functions take an optional ``progress`` callback, called with the fraction done (0 to 1).
A caller cancels by raising :class:`Cancelled` from that callback; the core function lets it
propagate, leaving no partial state behind. The GUI's workers use this, the CLI passes ``None``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

ProgressCallback = Callable[[float], None]


class Cancelled(Exception):  # noqa: N818 - it is a signal, not an error
    """Raised by a progress callback to stop the computation that called it."""


def report(progress: ProgressCallback | None, fraction: float) -> None:
    """Call ``progress(fraction)`` if a callback was given; ``fraction`` is clipped to [0, 1]."""
    if progress is not None:
        progress(min(1.0, max(0.0, float(fraction))))


def scaled(progress: ProgressCallback | None, start: float, stop: float) -> ProgressCallback | None:
    """A callback mapping a sub-task's 0..1 onto ``start..stop`` of ``progress``."""
    if progress is None:
        return None

    def sub(fraction: float) -> None:
        report(progress, start + (stop - start) * fraction)

    return sub


class Pace:
    """Whether a progress report is due: at most ``per_s`` a second (the first at once), and always
    the last (fraction 1); for reports that cost something to send (a Qt signal, a pipe)."""

    def __init__(self, per_s: float) -> None:
        self._interval = 1.0 / per_s
        self._next = 0.0  # time.monotonic() from which the next report is due

    def due(self, fraction: float) -> bool:
        now = time.monotonic()
        if now >= self._next or fraction >= 1.0:
            self._next = now + self._interval
            return True
        return False
