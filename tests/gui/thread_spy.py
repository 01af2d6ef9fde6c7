"""Which thread runs a function: for the tests that keep slow work off the GUI thread."""

from __future__ import annotations

import threading


def threads_calling(monkeypatch, owner, name: str) -> list[threading.Thread]:
    """Replace ``owner.name`` (a module's function or a class's method) by one that records the
    thread of each call before it runs the real one; returns that list, filled as calls come."""
    threads: list[threading.Thread] = []
    real = getattr(owner, name)

    def spy(*args, **kwargs):
        threads.append(threading.current_thread())
        return real(*args, **kwargs)

    monkeypatch.setattr(owner, name, spy)
    return threads
