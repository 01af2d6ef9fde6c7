"""A minimal, Qt-free event: callbacks connected to it are called, in order, with what it emits.

The workspace's events are emitted on the thread that changes the workspace; in the GUI that is
always the GUI thread (workers hand their results back through Qt signals first), so views may
touch widgets in their callbacks.
"""

from __future__ import annotations

from collections.abc import Callable


class Event:
    """Callbacks ``connect``-ed to this event are called with the arguments given to :meth:`emit`."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._callbacks: list[Callable[..., object]] = []

    def connect(self, callback: Callable[..., object]) -> None:
        """Call ``callback`` on every :meth:`emit` (once, however often it is connected)."""
        if callback not in self._callbacks:
            self._callbacks.append(callback)

    def disconnect(self, callback: Callable[..., object]) -> None:
        """Stop calling ``callback`` (no error if it was not connected)."""
        if callback in self._callbacks:
            self._callbacks.remove(callback)

    @property
    def connected(self) -> bool:
        """Whether any callback is connected (a costly payload need not be built otherwise)."""
        return bool(self._callbacks)

    def emit(self, *args: object) -> None:
        """Call each connected callback with ``args``."""
        for callback in list(self._callbacks):
            callback(*args)

    def __repr__(self) -> str:
        return f"Event({self.name!r}, {len(self._callbacks)} callbacks)"
