"""Background work that yields the CPU to the window: run in a thread of its own at a lower priority.

The live analyses (the Allan tab following the stream) take a core for seconds at a time: at 1 kHz x
24 gyros an analysis of the 6-minute ring is some 25 s of CPU. On two cores the window's GUI thread,
the reader draining the port and the recorder then waited for a core, and the plots' redraws took
2-3x their own CPU time. :func:`run_yielding` runs such work at nice :data:`BACKGROUND_NICE`, the
``nice`` command's default: when a core is free it runs at full speed; when the window's threads (nice
0) want the cores, the scheduler gives the work ~10 % of one against each of them (Linux CFS weights
110 against 1024). Threads the work starts (the gyros' threads of the analysis) inherit its priority.
A thread's priority can be lowered by anyone but raised again only with privileges, so the work gets a
thread of its own rather than lowering a pool thread for good. Linux only (elsewhere ``setpriority``
acts on the whole process): other systems run the work at the caller's priority.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable
from typing import TypeVar

#: the nice value of yielding work (``nice``'s default increment)
BACKGROUND_NICE = 10

T = TypeVar("T")


def lower_this_thread() -> None:
    """Lower the calling thread's priority to :data:`BACKGROUND_NICE` (never raise it; Linux only)."""
    if not sys.platform.startswith("linux"):
        return
    tid = threading.get_native_id()
    try:
        if os.getpriority(os.PRIO_PROCESS, tid) < BACKGROUND_NICE:
            os.setpriority(os.PRIO_PROCESS, tid, BACKGROUND_NICE)
    except OSError:  # a sandbox that forbids it: the work runs at the caller's priority
        return


def run_yielding(fn: Callable[[], T]) -> T:
    """``fn()`` in a new thread at :data:`BACKGROUND_NICE`, waited for; what it raises is raised here."""
    outcome: list = []

    def body() -> None:
        lower_this_thread()
        try:
            outcome.append((True, fn()))
        except BaseException as exc:  # handed to the caller, which reports it as before
            outcome.append((False, exc))

    thread = threading.Thread(target=body, name="vgyro-yielding", daemon=True)
    thread.start()
    thread.join()
    ok, value = outcome[0]
    if not ok:
        raise value
    return value
