"""A stage of :func:`~vgyro_gui.core.fusion.pipeline.fuse` run beside the others, in a thread of its own.

The comparison job needs no VG1 output: it can run while the filters do (the dynamic check no longer
runs here: its turntable run goes beside each filter's own pass, :class:`~.channels.Twin`). numpy and
the Kalman engines release the GIL in their array work, so on 2 cores the stages overlap;
the numbers are those of the same calls one after the other, to the bit (each stage's work is its own).
The thread makes its BLAS calls on one thread (:func:`~vgyro_gui.core.blas_threads.single_blas_thread`):
two threads sharing OpenBLAS's pool at once changed its rounding from run to run (3.7e-10 of VG2's
Allan deviation with 1 % of the rows missing; on one BLAS thread it is the serial run's, to the bit).
A wide array's stages, and an overnight record's, run one after the other (:func:`runs_beside`).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Generic, TypeVar

from vgyro_gui.core.blas_threads import single_blas_thread
from vgyro_gui.core.progress import Cancelled, ProgressCallback

T = TypeVar("T")

#: stages run beside each other for at most this many gyros; beyond, two Kalman engines' segments at
#: once would double the peak memory of a wide array (about 0.5 kB a sample at 6 states, growing with
#: the square of the states: some 600 MB a segment for 24 gyros)
CONCURRENT_MAX_GYROS = 8
#: ... and only while the whole fusion fits in this memory, bytes (issue 32's budget for ``vgyro fuse``):
#: the record's columns (the gyros and the time), the pipeline's own work and the job's, in float64
#: columns of the record's length, and what does not grow with the record, ...
MEMORY_BUDGET_BYTES = 2.5e9
#: ... the pipeline's work: one output and its Allan phase at a time (each output is measured as soon
#: as it is whole and let go; the data detrended in place), ...
PIPELINE_WORK_COLUMNS = 2.0
#: ... the comparison job's when it runs beside: one channel's output and its Allan phase, ...
BESIDE_WORK_COLUMNS = 2.0
#: ... and the interpreter, its libraries and the work of a bounded size (the Kalman engines' segments,
#: the ARMA fit's sample, the dynamic check), bytes: measured 0.37 GB beside the 12 h x 3 record at
#: 1 kHz (``vgyro fuse``, RSS sampled in-process, the comparison after the filters: the fusion's stages
#: at 1.77-2.17 GB, the record 1.04 GB; 3.87 GB before the pipeline's columns were cut from 7 to 2). On
#: 1e7 x 3, beside: 1.02 GB peak, the rule's 1.04 GB
FIXED_BYTES = 0.4e9


def runs_beside(gyros: int, samples: int) -> bool:
    """Whether a stage of a fusion of ``samples`` rows of ``gyros`` gyros runs in a thread beside the
    filters: at most :data:`CONCURRENT_MAX_GYROS` gyros, and the record, both stages' work and the fixed
    part within :data:`MEMORY_BUDGET_BYTES` (for 3 gyros up to 3.28e7 samples: 9.1 h at 1 kHz, 91 h at
    100 Hz)."""
    columns = gyros + 1 + PIPELINE_WORK_COLUMNS + BESIDE_WORK_COLUMNS
    fits = 8.0 * columns * samples + FIXED_BYTES <= MEMORY_BUDGET_BYTES
    return gyros <= CONCURRENT_MAX_GYROS and fits


class BesideJob(Generic[T]):
    """``work(progress)`` started at once in a thread of its own when :func:`runs_beside` allows it for
    ``gyros`` and ``samples`` (else run by :meth:`result`, in the caller's thread, after the filters).

    In its thread the work reports no progress (the caller's stages do); :meth:`result` waits for it
    and raises its exception, if any; :meth:`stop` makes it stop at its next progress point (it raises
    ``Cancelled`` there) and waits.
    """

    def __init__(
        self, work: Callable[[ProgressCallback | None], T], gyros: int, name: str, samples: int = 0
    ) -> None:
        self._work = work
        self._stopping = threading.Event()
        self._outcome: list[T | BaseException] = []
        self._thread: threading.Thread | None = None
        if runs_beside(gyros, samples):
            self._thread = threading.Thread(target=self._run, name=name, daemon=True)
            self._thread.start()

    @property
    def threaded(self) -> bool:
        """Whether the work runs in a thread of its own."""
        return self._thread is not None

    def _run(self) -> None:
        try:
            with single_blas_thread():  # OpenBLAS's threads stay the caller's: the same rounding each run
                self._outcome.append(self._work(self._check))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread by result()
            self._outcome.append(exc)

    def _check(self, _fraction: float) -> None:
        if self._stopping.is_set():
            raise Cancelled

    def result(self, progress: ProgressCallback | None = None) -> T:
        """The work's result: waited for, or computed now (reporting to ``progress``) without a thread."""
        if self._thread is None:
            return self._work(progress)
        self._thread.join()
        outcome = self._outcome[0]
        if isinstance(outcome, BaseException):
            raise outcome
        return outcome

    def stop(self) -> None:
        """Stop the work at its next progress point and wait for its thread (if it has one)."""
        self._stopping.set()
        if self._thread is not None:
            self._thread.join()
