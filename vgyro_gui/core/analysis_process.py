"""The noise analysis in a process of its own, at the lowest priority: the live analyses, off the
window's GIL and behind the stream's own work.

A live analysis of 24 gyros at 1 kHz (the 6-minute ring) holds the GIL in its Python parts (the fits,
the tone test's statistics) and a core for half of the time (``gui.acquisition.analysis_pacer``). In
the window's process the plots' redraw waited for both: measured with ``bench_live_hour.py`` on 2
cores, the redraw's wall time was 21.7-24.4 ms at the median with the analyses in the window and
17.5 ms with the same analyses, as often, in a process of their own (round 14's note).

:class:`AnalysisProcess` runs :func:`~vgyro_gui.core.analysis.analyze_recording` in a child started
on first use (multiprocessing's ``spawn``: a fork of a process with Qt's and the reader's threads
is not safe) and kept for the next analyses, one at a time; the child lowers its own priority by
:data:`NICENESS` and takes Linux's idle scheduling class (``SCHED_IDLE``, where the kernel has it), so
the cores go to the reader, the recorder and the plots first (a nice-19 task may keep its core to the
end of its slice when the GUI thread wakes for a redraw; an idle-class one gives it up at once). The
recording is sent whole (pickled: about 0.1 s for 6 minutes of 24 gyros and 24 accelerometers at
1 kHz) and the result comes back the same way; the numbers are those of ``analyze_recording`` in the caller's
process. The child's progress reaches the caller's ``progress`` (at most :data:`PROGRESS_PER_S` a
second); a ``Cancelled`` raised there ends the child (the next analysis starts another), and so does
any other interruption of the wait. The child's failures are raised in the caller: a ``DataError``
as itself, anything else as a ``RuntimeError`` naming it.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from multiprocessing.connection import Connection

from vgyro_gui.core.progress import Pace, ProgressCallback, report
from vgyro_gui.errors import DataError

#: added to the child's nice value (19: the lowest priority Linux has; the child never raises it back)
NICENESS = 19
#: the child's scheduling class where Linux has it: the lowest weight (3, against nice 19's 15; on a
#: busy machine the analyses still progress, slower) and given up at once to any task that wakes
IDLE_POLICY = getattr(os, "SCHED_IDLE", None)
#: progress messages the child sends at most, a second
PROGRESS_PER_S = 10.0
#: the caller looks at its ``progress`` (a Cancel) this often while it waits, s
POLL_S = 0.1


class AnalysisProcess:
    """``analyze_recording`` in a child process of low priority (see the module docstring)."""

    def __init__(self) -> None:
        self._process: multiprocessing.process.BaseProcess | None = None
        self._conn: Connection | None = None
        self._lock = threading.Lock()  # one analysis at a time

    @property
    def pid(self) -> int | None:
        """The child's process id while it runs, else None."""
        return self._process.pid if self._process is not None and self._process.is_alive() else None

    def analyse(
        self, recording, settings, progress: ProgressCallback | None = None, cores: int | None = None
    ):
        """``analyze_recording(recording, settings, progress, cores)`` in the child: its
        ``RecordingAnalysis``."""
        with self._lock:
            conn = self._started()
            try:
                conn.send((recording, settings, cores))
                kind, value = self._wait(conn, progress)
            except BaseException:
                self._stop()  # mid-analysis (a Cancel, a failure to send or receive): a new child next time
                raise
        if kind == "done":
            return value
        if kind == "data error":
            raise DataError(value)
        raise RuntimeError(f"the analysis failed in its process: {value}")

    def shutdown(self) -> None:
        """End the child (an analysis running in it is dropped)."""
        with self._lock:
            self._stop()

    def _started(self) -> Connection:
        if self._process is None or not self._process.is_alive():
            self._stop()
            context = multiprocessing.get_context("spawn")
            mine, theirs = context.Pipe()
            self._process = context.Process(target=serve, args=(theirs,), name="vgyro-analysis", daemon=True)
            self._process.start()
            theirs.close()
            self._conn = mine
        assert self._conn is not None
        return self._conn

    def _wait(self, conn: Connection, progress: ProgressCallback | None) -> tuple[str, object]:
        """The child's answer, ``(kind, value)``, its progress reported meanwhile."""
        fraction = 0.0
        while True:
            if not conn.poll(POLL_S):
                report(progress, fraction)  # a Cancel is raised from here
                continue
            try:
                kind, value = conn.recv()
            except EOFError:
                raise RuntimeError(f"the analysis process ended mid-analysis ({self._ended()})") from None
            if kind != "progress":
                return kind, value
            fraction = value
            report(progress, fraction)

    def _ended(self) -> str:
        """How the child ended (it closed its pipe): its exit code, or its signal."""
        if self._process is None:
            return "no process"
        self._process.join(timeout=5)
        code = self._process.exitcode
        return f"killed by signal {-code}" if code is not None and code < 0 else f"exit code {code}"

    def _stop(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._process is not None:
            if self._process.is_alive():
                self._process.kill()
            self._process.join(timeout=10)
            self._process = None


def lower_priority() -> None:
    """The calling process' priority down by :data:`NICENESS`, and into :data:`IDLE_POLICY` (the threads
    it starts after inherit both)."""
    os.nice(NICENESS)
    if IDLE_POLICY is not None:
        try:
            os.sched_setscheduler(0, IDLE_POLICY, os.sched_param(0))
        except OSError:  # a kernel or a container without it: nice alone
            pass


def serve(conn: Connection) -> None:
    """The child: at low priority, analyse each recording sent until the pipe closes."""
    from vgyro_gui.core.analysis import analyze_recording

    lower_priority()
    pace = Pace(PROGRESS_PER_S)

    def sent(fraction: float) -> None:
        if pace.due(fraction):
            conn.send(("progress", fraction))

    while True:
        try:
            recording, settings, cores = conn.recv()
        except EOFError:
            return
        try:
            conn.send(("done", analyze_recording(recording, settings, sent, cores)))
        except DataError as exc:
            conn.send(("data error", str(exc)))
        except Exception as exc:  # noqa: BLE001 - any failure goes to the caller, named
            conn.send(("failed", f"{type(exc).__name__}: {exc}"))
