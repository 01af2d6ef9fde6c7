"""Background computation for the GUI: QThreadPool jobs where the latest request wins.

A :class:`TaskRunner` runs one kind of computation (an Allan sweep, a filter run, a file load).
``submit(fn)`` cancels the job it supersedes and starts ``fn(progress)`` on the thread pool; the
runner forwards progress (at most :data:`PROGRESS_REPORTS_PER_S` reports a second) and the result
of the current job only, so a superseded job's result is dropped. ``fn`` receives a progress
callback (see :mod:`vgyro_gui.core.progress`) that raises ``Cancelled`` once the job is cancelled or
superseded; a job that returns after its cancel (its last step made no progress report) is reported
as cancelled, its result dropped.

After :meth:`TaskRunner.shutdown` (the window closing) a runner starts no job and reports nothing: a job
still running finishes on its own, and its result is dropped. Nothing a job reports once the runner's
Qt objects are gone raises (a closed window has no one to tell).

Closing the window during a job must not freeze it (a joint fit between two progress reports took
3 s): :func:`close_all` cancels the job of every runner under the window at once, and from then on
their :meth:`TaskRunner.shutdown` waits at most :data:`CLOSING_WAIT_S` for its job; the jobs stop
at their next progress report on their own, and ``vgyro gui`` waits for the thread pool only once
the window is gone.
"""

from __future__ import annotations

import sys
import threading
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, QRunnable, QThreadPool, Signal

from vgyro_gui.core.progress import Cancelled, Pace, ProgressCallback
from vgyro_gui.errors import VgyroError

Job = Callable[[ProgressCallback], Any]

#: once :func:`close_all` was called, how long a runner's shutdown waits for its job, s (what a job
#: between two progress reports needs to stop; more is left to the thread pool after the window)
CLOSING_WAIT_S = 0.05
#: the most progress reports a job sends the GUI thread a second, besides its first and its 1.0 (a
#: progress bar shows no more; each is a queued slot there and often a repaint of the bar: the
#: analysis of a 24-gyro ring reports ~600 times in 3 s, every few seconds while the Allan tab follows
#: a live recording). A job's cancel is still checked at every report.
PROGRESS_REPORTS_PER_S = 20.0


def close_all(root: QObject) -> int:
    """``root`` (the window) is closing: shut every runner under it down without waiting (each job
    is cancelled and stops at its next progress report; its result goes nowhere), and let their
    later :meth:`TaskRunner.shutdown` wait :data:`CLOSING_WAIT_S` at most. Returns how many had a
    job running."""
    runners = root.findChildren(TaskRunner)
    running = sum(runner.running for runner in runners)
    for runner in runners:
        runner.closing = True
        runner.shutdown(0.0)
    return running


class _JobSignals(QObject):
    progress = Signal(int, float)
    finished = Signal(int, object)
    failed = Signal(int, str)
    cancelled = Signal(int)


class _JobRunnable(QRunnable):
    """Runs ``fn(progress)`` once on a pool thread and reports through ``signals``."""

    def __init__(
        self,
        job_id: int,
        fn: Job,
        signals: _JobSignals,
        cancel: threading.Event,
        done: Callable[[], None],
    ) -> None:
        super().__init__()
        self.setAutoDelete(True)
        self._id, self._fn, self._signals, self._cancel, self._done = job_id, fn, signals, cancel, done
        self._pace = Pace(PROGRESS_REPORTS_PER_S)

    def _progress(self, fraction: float) -> None:
        if self._cancel.is_set():
            raise Cancelled()
        if self._pace.due(fraction):
            self._emit(self._signals.progress, fraction)

    def _emit(self, signal, *args) -> None:
        """Emit ``signal(job id, *args)``; nothing when the runner's signal object is already deleted
        (the window closed while this job ran: the result has no one to go to)."""
        try:
            signal.emit(self._id, *args)
        except RuntimeError:  # "Signal source has been deleted"
            self._cancel.set()

    def run(self) -> None:
        try:
            if self._cancel.is_set():
                raise Cancelled()
            result = self._fn(self._progress)
        except Cancelled:
            self._emit(self._signals.cancelled)
        except VgyroError as exc:
            self._emit(self._signals.failed, str(exc))
        except (ArithmeticError, np.linalg.LinAlgError) as exc:  # the numbers, not the program
            traceback.print_exc(file=sys.stderr)
            self._emit(
                self._signals.failed,
                f"the computation failed on these numbers ({exc}): the data may be constant, too short "
                "or outside the range the analysis handles",
            )
        except Exception as exc:  # a bug: shown to the user and printed in full, never swallowed
            traceback.print_exc(file=sys.stderr)
            self._emit(self._signals.failed, f"internal error: {exc!r} (details on stderr)")
        else:
            if self._cancel.is_set():  # cancelled after its last progress report: still cancelled
                self._emit(self._signals.cancelled)
            else:
                self._emit(self._signals.finished, result)
        finally:
            self._done()


class TaskRunner(QObject):
    """One kind of background computation; the latest request wins.

    Signals carry the current job's progress (0..1), result, failure message, or cancellation;
    ``running`` tells whether the current job is still going.
    """

    progress = Signal(float)
    finished = Signal(object)
    failed = Signal(str)
    cancelled = Signal()
    running_changed = Signal(bool)

    def __init__(self, parent: QObject | None = None, pool: QThreadPool | None = None) -> None:
        super().__init__(parent)
        self._pool = pool or QThreadPool.globalInstance()
        self._signals = _JobSignals()
        self._signals.progress.connect(self._on_progress)
        self._signals.finished.connect(self._on_finished)
        self._signals.failed.connect(self._on_failed)
        self._signals.cancelled.connect(self._on_cancelled)
        self._current = 0
        self._cancel_current = threading.Event()
        self._running = False
        self._closed = False
        self._active = 0
        self._idle = threading.Condition()
        self.closing = False  # set by close_all: shutdown no longer waits for the job

    @property
    def running(self) -> bool:
        """True while the current (latest) job has not reported back."""
        return self._running

    def submit(self, fn: Job) -> int:
        """Start ``fn(progress)`` in the pool, superseding (cancelling) the current job.

        Returns the job's number, or 0 (nothing started) once the runner is shut down.
        """
        if self._closed:
            return 0
        self._cancel_current.set()
        self._current += 1
        self._cancel_current = threading.Event()
        self._set_running(True)
        with self._idle:
            self._active += 1
        job = _JobRunnable(self._current, fn, self._signals, self._cancel_current, self._job_done)
        self._pool.start(job)
        return self._current

    def cancel(self) -> None:
        """Ask the current job to stop at its next progress report."""
        self._cancel_current.set()

    def wait(self, timeout_s: float = 30.0) -> bool:
        """Block until no job of this runner is executing (shutdown and tests); False on timeout."""
        with self._idle:
            return self._idle.wait_for(lambda: self._active == 0, timeout=timeout_s)

    def shutdown(self, timeout_s: float = 30.0) -> bool:
        """Cancel and wait for this runner's jobs (call before the window closes; after
        :func:`close_all`, at most :data:`CLOSING_WAIT_S`); from then on the runner starts nothing
        and reports nothing."""
        self._closed = True
        self.cancel()
        return self.wait(min(timeout_s, CLOSING_WAIT_S) if self.closing else timeout_s)

    def _job_done(self) -> None:
        with self._idle:
            self._active -= 1
            self._idle.notify_all()

    def _set_running(self, running: bool) -> None:
        if running != self._running:
            self._running = running
            self.running_changed.emit(running)

    def _is_current(self, job_id: int) -> bool:
        return job_id == self._current and not self._closed

    def _on_progress(self, job_id: int, fraction: float) -> None:
        if self._is_current(job_id):
            self.progress.emit(fraction)

    def _on_finished(self, job_id: int, result: object) -> None:
        if self._is_current(job_id):
            self._set_running(False)
            self.finished.emit(result)

    def _on_failed(self, job_id: int, message: str) -> None:
        if self._is_current(job_id):
            self._set_running(False)
            self.failed.emit(message)

    def _on_cancelled(self, job_id: int) -> None:
        if self._is_current(job_id):
            self._set_running(False)
            self.cancelled.emit()
