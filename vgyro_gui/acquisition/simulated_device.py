"""A simulated gyro array on a pseudo-terminal: what ``vgyro serve-sim`` and the GUI's demo serve.

The device opens a pty (``os.openpty``), puts it in raw mode and streams frames of the chosen wire
format from its own thread, paced by deadlines (frame k is due at ``start + k / rate_hz``, so the
long-run rate is exact and a late tick is caught up). The rates are
:class:`vgyro_gui.core.simulation.gyro_array.ArraySimulator` noise at the paper's levels.

Readers open :attr:`SimulatedDevice.port`, a symlink in a private temporary directory that points
at the current ``/dev/pts/N``: after :meth:`~SimulatedDevice.disconnect` the link is gone (opening it
fails as for an unplugged device) and :meth:`~SimulatedDevice.reconnect` points it at a new pty.

Accounting: every sequence number the device steps through is exactly one of ``frames_sent``
(written whole, intact or ``corrupted``), ``dropped`` (left out on purpose), ``overflowed`` (not
written because nobody read the port and the output queue was full), ``offline`` (due while
disconnected, or still queued at the disconnect) or ``queued`` (waiting for room in the pty).
See :class:`SimCounters`.
"""

from __future__ import annotations

import errno
import math
import os
import random
import shutil
import tempfile
import threading
import time
import tty
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vgyro_gui.acquisition.aux_channels import AuxChannels
from vgyro_gui.acquisition.faults import FaultInjector
from vgyro_gui.acquisition.protocol import Frame, WireFormat, format_from_name
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator, GyroNoise
from vgyro_gui.errors import DataError, DeviceError

#: output queue limit, bytes: past it, new frames are counted as overflowed instead of queued
QUEUE_LIMIT = 64 * 1024


@dataclass(frozen=True)
class SimCounters:
    """What a :class:`SimulatedDevice` did so far (a snapshot).

    Attributes
    ----------
    frames_sent : int
        Frames written whole to the pty, intact or corrupted.
    corrupted : int
        Of ``frames_sent``, frames damaged on purpose (the parser rejects each of them).
    dropped : int
        Sequence numbers skipped on purpose (``drop``).
    overflowed : int
        Frames never written because the output queue was full (nobody read the port).
    offline : int
        Frames due while disconnected, plus those still queued at the disconnect.
    garbage_bytes : int
        Junk bytes written between frames.
    bytes_sent : int
        All bytes written, frames and junk.
    reconnects : int
        Calls of :meth:`SimulatedDevice.reconnect`.
    queued : int
        Frames waiting in the output queue for room in the pty (not yet counted as sent).
    """

    frames_sent: int = 0
    corrupted: int = 0
    dropped: int = 0
    overflowed: int = 0
    offline: int = 0
    garbage_bytes: int = 0
    bytes_sent: int = 0
    reconnects: int = 0
    queued: int = 0

    @property
    def intact(self) -> int:
        """Frames that reached the pty undamaged."""
        return self.frames_sent - self.corrupted

    @property
    def sequence_numbers(self) -> int:
        """Sequence numbers stepped through: sent + dropped + overflowed + offline + queued."""
        return self.frames_sent + self.dropped + self.overflowed + self.offline + self.queued


def _fraction(name: str, value: float, upper_open: bool) -> float:
    value = float(value)
    if not (0.0 <= value < 1.0 or (value == 1.0 and not upper_open)):
        raise DataError(f"{name}: {value!r} is not a fraction in [0, 1{')' if upper_open else ']'}")
    return value


class SimulatedDevice:
    """A gyro array streaming frames on a pseudo-terminal.

    Parameters
    ----------
    fmt : str or AsciiFormat or BinaryFormat or SpecFormat
        The wire format, or its name ("ascii", "binary"); a frame description's other channels
        (acc, temp, mag) are sent as :class:`AuxChannels` readings.
    rate_hz : float
        Frames per second.
    garbage : float
        Fraction of the byte stream that is junk inserted between frames, in [0, 1).
    corrupt : float
        Fraction of frames damaged (one byte changed, always detectable), in [0, 1].
    drop : float
        Fraction of frames left out (their sequence numbers skipped), in [0, 1).
    seed : int, optional
        Seeds both the noise and the faults; None for fresh entropy.
    noises : sequence of GyroNoise, optional
        One per gyro; default the paper's Table 1 levels (``PAPER_PRESET``), repeated for as many
        gyros as the format carries.
    queue_limit : int
        Bytes the device queues while the pty is full before it counts frames as overflowed.
    frames : int, optional
        Step through this many sequence numbers, then go quiet (still connected); None: endless.

    Attributes
    ----------
    port : str
        The path a reader opens: a symlink, stable across :meth:`reconnect`, to the current pty.
    device : str
        The current pty itself (``/dev/pts/N``).
    fmt : AsciiFormat or BinaryFormat
        The wire format in use.

    Notes
    -----
    Writes never block: the pty master is non-blocking; what the kernel buffer cannot take waits in a
    queue of whole frames, and frames that find the queue past ``queue_limit`` are not sent but
    counted in ``overflowed`` (their sequence numbers are skipped, so a reader sees them as dropped).
    ``stop()`` ends the device for good; use a new one to stream again.
    """

    def __init__(
        self,
        fmt: str | WireFormat = "ascii",
        rate_hz: float = 100.0,
        garbage: float = 0.0,
        corrupt: float = 0.0,
        drop: float = 0.0,
        seed: int | None = None,
        noises: Sequence[GyroNoise] | None = None,
        queue_limit: int = QUEUE_LIMIT,
        frames: int | None = None,
    ) -> None:
        if isinstance(fmt, str):
            fmt = format_from_name(fmt, n_gyros=len(PAPER_PRESET if noises is None else noises))
        self.fmt: WireFormat = fmt
        if noises is None:  # the paper's three gyros, repeated for a wider array
            noises = [PAPER_PRESET[i % len(PAPER_PRESET)] for i in range(fmt.n_gyros)]
        if self.fmt.n_gyros != len(noises):
            raise DataError(f"simulator: the format carries {self.fmt.n_gyros} gyros, noises {len(noises)}")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise DataError(f"simulator: rate {rate_hz!r} Hz, expected a positive frame rate")
        self.rate_hz = float(rate_hz)
        self.garbage = _fraction("garbage", garbage, upper_open=True)
        self.corrupt = _fraction("corrupt", corrupt, upper_open=False)
        self.drop = _fraction("drop", drop, upper_open=True)
        self._noise = ArraySimulator(noises, self.rate_hz, seed=seed)
        self._rng = random.Random(self._noise.seed)
        self._faults = FaultInjector(self.fmt, self.garbage, self._rng)
        if self.corrupt and not self._faults.can_corrupt:
            raise DataError(
                f"corrupt: {self.fmt!r} has no checksum, so a damaged frame would not be detected"
            )
        self._aux = AuxChannels(getattr(self.fmt, "aux_names", ()), self._noise.seed)
        self._queue_limit = queue_limit
        self._frames = frames
        self._block = np.empty((0, len(noises)))
        self._block_at = 0
        self._slot = 0  # frames due so far (the unwrapped sequence number)
        self._counts = dict.fromkeys(SimCounters.__dataclass_fields__, 0)
        del self._counts["queued"]
        self._queue: deque[tuple[bytes, bool, bool]] = deque()  # (bytes, is a frame, corrupted)
        self._queued_bytes = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._dir = Path(tempfile.mkdtemp(prefix="vgyro-sim-"))
        self.port = str(self._dir / "ttySIM0")
        self._master: int | None = None
        self.device = ""
        self._open_pty()

    # -- the pty ---------------------------------------------------------------------------------

    def _open_pty(self) -> None:
        master, slave = os.openpty()
        try:
            tty.setraw(slave)
            self.device = os.ttyname(slave)
        finally:
            os.close(slave)  # the terminal settings stay with the pty while the master is open
        os.set_blocking(master, False)
        self._master = master
        link = self._dir / "ttySIM0.new"
        link.unlink(missing_ok=True)
        os.symlink(self.device, link)
        os.replace(link, self.port)

    def _close_pty(self) -> None:
        Path(self.port).unlink(missing_ok=True)
        if self._master is not None:
            os.close(self._master)
            self._master = None
        lost = sum(1 for _, is_frame, _ in self._queue if is_frame)
        self._counts["offline"] += lost
        self._queue.clear()
        self._queued_bytes = 0

    @property
    def connected(self) -> bool:
        """Whether the device is plugged in (between :meth:`disconnect` and :meth:`reconnect`, not)."""
        return self._master is not None

    def disconnect(self) -> None:
        """The device vanishes: the pty closes (reads on it fail) and :attr:`port` disappears.

        The device keeps counting: frames due meanwhile are counted as ``offline``.
        """
        with self._lock:
            if self._master is None:
                raise DeviceError(f"{self.port}: the simulated device is already disconnected")
            self._close_pty()

    def reconnect(self) -> None:
        """The device returns on a new pty, at the same :attr:`port` path."""
        with self._lock:
            if self._master is not None:
                raise DeviceError(f"{self.port}: the simulated device is already connected")
            if self._stop.is_set():
                raise DeviceError(f"{self.port}: the simulated device was stopped")
            self._open_pty()
            self._counts["reconnects"] += 1

    # -- streaming -------------------------------------------------------------------------------

    def start(self) -> SimulatedDevice:
        """Start streaming from a background thread; returns the device."""
        if self._thread is not None:
            raise DeviceError(f"{self.port}: the simulated device was already started")
        self._thread = threading.Thread(target=self._run, name="vgyro-sim", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop streaming, join the thread, close the pty and remove :attr:`port`. Idempotent."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self._lock:
            self._close_pty()
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> SimulatedDevice:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def counters(self) -> SimCounters:
        """A snapshot of what the device did so far."""
        with self._lock:
            queued = sum(1 for _, is_frame, _ in self._queue if is_frame)
            return SimCounters(**self._counts, queued=queued)

    @property
    def finished(self) -> bool:
        """Whether all ``frames`` are due and the output queue is empty (never, when endless)."""
        with self._lock:
            return self._frames is not None and self._slot >= self._frames and not self._queue

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        with self._lock:  # the first block before the clock starts: its first call imports scipy
            # (0.3-0.6 s), which would otherwise let that many frames fall due and go out in a burst
            self._refill()
        start = time.monotonic()
        last = math.inf if self._frames is None else self._frames
        while not self._stop.is_set():
            due = min(math.floor((time.monotonic() - start) / period) + 1, last)  # frames due by now
            self._emit(due - self._slot)
            wait = period if self._slot >= last else start + self._slot * period - time.monotonic()
            self._stop.wait(max(0.0, wait))

    def _rates(self) -> np.ndarray:
        """The next row of simulated rates (deg/s), generated a second at a time.

        A block costs about the same whatever its length (the flicker bank's 19 filters are called
        once per block and gyro set: 3.9 ms for 10 frames of 24 gyros, 1.9 ms for 100), so tenths
        of a second cost 4 % of a core at 100 Hz and seconds 0.2 %.
        """
        self._refill()
        row = self._block[self._block_at]
        self._block_at += 1
        return row

    def _refill(self) -> None:
        """The next second of rates, once the last block is used up."""
        if self._block_at == len(self._block):
            self._block = self._noise.next_block(max(1, round(self.rate_hz)))
            self._block_at = 0

    def _emit(self, count: int) -> None:
        """Emit the next ``count`` frames (possibly none) and write what the pty takes."""
        with self._lock:
            for _ in range(count):
                self._emit_one()
            self._flush()

    def _emit_one(self) -> None:
        slot = self._slot
        self._slot += 1
        rates = tuple(self._rates().tolist())
        counts = self._counts
        if self._master is None:
            counts["offline"] += 1
            return
        if self.drop and self._rng.random() < self.drop:
            counts["dropped"] += 1
            return
        data = self.fmt.encode(Frame(slot, rates, slot / self.rate_hz, self._aux.next()))
        junk = self._faults.junk_before(len(data))
        if self._queued_bytes + len(junk) + len(data) > self._queue_limit:
            # what the pty takes first: a device late by its own CPU (this process starved on a busy
            # machine) emits the frames due at once, and they overflowed here before one was written
            self._flush()
        if self._queued_bytes + len(junk) + len(data) > self._queue_limit:
            counts["overflowed"] += 1
            return
        corrupted = bool(self.corrupt) and self._rng.random() < self.corrupt
        if corrupted:
            data = self._faults.corrupt(data)
        if junk:
            self._queue.append((junk, False, False))
        self._queue.append((data, True, corrupted))
        self._queued_bytes += len(junk) + len(data)

    def _flush(self) -> None:
        """Write queued bytes until the pty is full; count what went out whole."""
        counts = self._counts
        while self._queue and self._master is not None:
            data, is_frame, corrupted = self._queue[0]
            try:
                written = os.write(self._master, data)
            except BlockingIOError:
                return
            except OSError as exc:  # EIO: the pty is hanging up; try again on the next tick
                if exc.errno == errno.EIO:
                    return
                raise
            counts["bytes_sent"] += written
            if not is_frame:
                counts["garbage_bytes"] += written
            self._queued_bytes -= written
            if written < len(data):
                self._queue[0] = (data[written:], is_frame, corrupted)
                return
            self._queue.popleft()
            if is_frame:
                counts["frames_sent"] += 1
                counts["corrupted"] += corrupted
