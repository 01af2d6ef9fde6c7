"""A preallocated ring buffer of frames: one writer thread, any number of readers that never block it.

The serial reader thread appends blocks of frames; the GUI (from a ~30 Hz timer) and the recorder take
copies. The writer never waits for a reader: it claims the slots it is about to overwrite, writes them,
then publishes the new total. A reader copies the span it wants without any lock and afterwards
discards the oldest frames of its copy that the writer may have overwritten meanwhile (a seqlock-like
scheme with a single writer), so a snapshot is always consistent, at worst a little shorter.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: one hour at 100 Hz
DEFAULT_CAPACITY = 360_000


@dataclass(frozen=True, eq=False)
class FrameBlock:
    """Consecutive frames as they came from a port, before they are given recording times.

    Attributes
    ----------
    host_t : ndarray (k,)
        Monotonic host time of arrival (``time.monotonic``), s.
    seq : ndarray (k,) of int64
        Sequence numbers, unwrapped (strictly increasing across the counter's wrap-around).
    rates : ndarray (k, n)
        Angular rates, deg/s.
    device_t : ndarray (k,) or None
        The device's own time stamps, s, when the wire format carries them.
    gap_before : ReconnectGap or None
        Set on the first block after the port came back: the interruption before this block.
    aux : ndarray (k, m) or None
        The other channels of a frame description (acc m/s^2, temp degC, mag uT), when it has any.
    t : ndarray (k,) or None
        The reader's time base (:mod:`vgyro_gui.acquisition.time_base`), s since its first frame;
        None: ``seq`` over the nominal rate (or ``device_t``) is the time.
    """

    host_t: np.ndarray
    seq: np.ndarray
    rates: np.ndarray
    device_t: np.ndarray | None = None
    gap_before: ReconnectGap | None = None
    aux: np.ndarray | None = None
    t: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.seq.shape[0])

    def select(self, keep: np.ndarray) -> FrameBlock:
        """The frames where boolean ``keep`` is true (the gap stays with the block)."""

        def part(values: np.ndarray | None) -> np.ndarray | None:
            return None if values is None else values[keep]

        return FrameBlock(
            self.host_t[keep], self.seq[keep], self.rates[keep], part(self.device_t), self.gap_before,
            part(self.aux), part(self.t),
        )  # fmt: skip


@dataclass(frozen=True)
class ReconnectGap:
    """An interruption of the stream: the last frame before it and the first frame after it.

    Attributes
    ----------
    host_t_before, host_t_after : float
        Monotonic host times of the two frames, s.
    seq_before, seq_after : int
        Their unwrapped sequence numbers; ``seq_after - seq_before - 1`` frames never arrived.
    reason : str
        ``"reconnect"`` (the port vanished and came back), ``"restart"`` (the device's counter
        started again), ``"silence"`` (no frame for longer than the counter shows) or ``"lost"``
        (more frames lost than the counter can tell). In every case the step in the unwrapped
        numbers follows the host time elapsed.
    """

    host_t_before: float
    host_t_after: float
    seq_before: int
    seq_after: int
    reason: str = "reconnect"

    @property
    def missing(self) -> int:
        """Sequence numbers skipped over the interruption."""
        return max(0, self.seq_after - self.seq_before - 1)


class Span(NamedTuple):
    """Copies of consecutive frames, oldest first: times in s, rates in deg/s."""

    t: np.ndarray
    host_t: np.ndarray
    seq: np.ndarray
    rates: np.ndarray


@dataclass(frozen=True, eq=False)
class Chunk:
    """The frames with total indices ``start`` to ``stop - 1`` (see :meth:`RingBuffer.since`).

    ``start`` is later than the index asked for when the writer had already overwritten the frames
    in between (the reader fell more than a capacity behind).
    """

    start: int
    stop: int
    span: Span


class RingBuffer:
    """Preallocated arrays of the last ``capacity`` frames of ``n_channels`` rates.

    Parameters
    ----------
    capacity : int
        Frames kept (default one hour at 100 Hz). Memory: ``capacity * (24 + 8 * n_channels)`` bytes.
    n_channels : int
        Rates per frame (gyros).

    Notes
    -----
    Exactly one thread may call :meth:`write`. Any thread may call :meth:`snapshot` and :meth:`since`.
    """

    def __init__(self, capacity: int = DEFAULT_CAPACITY, n_channels: int = 3) -> None:
        if capacity < 1 or n_channels < 1:
            raise ValueError(f"capacity and n_channels must be positive, got {capacity}, {n_channels}")
        self.capacity = int(capacity)
        self.n_channels = int(n_channels)
        self._t = np.zeros(self.capacity)
        self._host_t = np.zeros(self.capacity)
        self._seq = np.zeros(self.capacity, dtype=np.int64)
        self._rates = np.zeros((self.capacity, self.n_channels))
        # Frames with total index < _claimed may be in the arrays or being written; those with index
        # < _total are complete. Slots of indices below _claimed - capacity are being reused.
        self._claimed = 0
        self._total = 0

    @property
    def total_written(self) -> int:
        """Frames written since creation (not bounded by the capacity)."""
        return self._total

    def __len__(self) -> int:
        """Frames currently held (at most ``capacity``)."""
        return min(self._total, self.capacity)

    def write(self, t: np.ndarray, host_t: np.ndarray, seq: np.ndarray, rates: np.ndarray) -> None:
        """Append ``k`` frames (writer thread only): times in s, ``rates`` shaped (k, n_channels)."""
        columns = [np.asarray(a).reshape(-1) for a in (t, host_t, seq)]
        columns.append(np.asarray(rates, dtype=float).reshape(-1, self.n_channels))
        k = columns[-1].shape[0]
        if any(c.shape[0] != k for c in columns):
            raise ValueError(
                f"t, host_t, seq and rates must have the same length, got {[len(c) for c in columns]}"
            )
        if k == 0:
            return
        skip = max(0, k - self.capacity)  # a block longer than the buffer: only its end survives
        columns = [c[skip:] for c in columns]
        self._claimed = self._total + k
        for lo, hi, src in self._slots(self._total + skip, self._total + k):
            for array, column in zip((self._t, self._host_t, self._seq, self._rates), columns):
                array[lo:hi] = column[src : src + hi - lo]
        self._total = self._claimed

    def snapshot(self, last: int | None = None) -> Span:
        """Copies of the newest ``last`` frames (all held frames when None), oldest first."""
        stop = self._total
        count = len(self) if last is None else max(0, min(int(last), len(self)))
        return self._copy(stop - count, stop).span

    def since(self, index: int) -> Chunk:
        """Copies of the frames written after the first ``index`` ones (``index``: a total count).

        Pass the returned ``stop`` as the next ``index`` to consume every frame exactly once.
        """
        stop = self._total
        start = min(max(int(index), stop - self.capacity, 0), stop)
        return self._copy(start, stop)

    def _copy(self, start: int, stop: int) -> Chunk:
        parts = [(lo, hi) for lo, hi, _ in self._slots(start, stop)]
        arrays = [
            np.concatenate([a[lo:hi] for lo, hi in parts]) if parts else a[:0].copy()
            for a in (self._t, self._host_t, self._seq, self._rates)
        ]
        # Whatever the writer claimed while we copied may have overwritten our oldest frames.
        valid_from = max(start, self._claimed - self.capacity)
        cut = min(valid_from, stop) - start
        return Chunk(start + cut, stop, Span(*(a[cut:] for a in arrays)))

    def _slots(self, start: int, stop: int) -> list[tuple[int, int, int]]:
        """Array slices ``(lo, hi, offset in the span)`` holding total indices ``start..stop-1``."""
        out = []
        index = start
        while index < stop:
            lo = index % self.capacity
            hi = min(self.capacity, lo + (stop - index))
            out.append((lo, hi, index - start))
            index += hi - lo
        return out
