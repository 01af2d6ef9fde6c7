"""One live acquisition: the reader thread, the optional simulated device, the recorder, the history.

No Qt here: :class:`LiveSession` owns the threads (``SimulatedDevice``, ``SerialSource``,
``Recorder``) and starts and stops them; :class:`LiveHistory` is the GUI thread's own contiguous copy
of the frames (appended from the ring buffer at each redraw, so the plots get array views, never a
full copy of the ring per frame drawn).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vgyro_gui.acquisition.block_sums import BlockSums
from vgyro_gui.acquisition.format_options import build_format
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import WireFormat, format_from_spec, gyro_names
from vgyro_gui.acquisition.recorder import Recorder
from vgyro_gui.acquisition.ring_buffer import DEFAULT_CAPACITY, FrameBlock, RingBuffer
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.source_stats import SourceStats
from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError, DeviceError
from vgyro_gui.io.gaps import find_gaps

if TYPE_CHECKING:
    from vgyro_gui.acquisition.simulated_device import SimulatedDevice

#: wire-format choices offered to the operator: key -> (label, format name, options)
WIRE_FORMATS: dict[str, tuple[str, str, dict[str, bool]]] = {
    "ascii": ("ASCII  seq,g1,g2,g3", "ascii", {}),
    "ascii-checksum": ("ASCII with *hh checksum", "ascii", {"checksum": True}),
    "binary": ("Binary frames, CRC-16", "binary", {}),
}


@dataclass(frozen=True)
class SourceChoice:
    """What to connect to.

    Attributes
    ----------
    port : str or None
        A serial device path; None for the built-in simulated array.
    settings : PortSettings
        How to open the port.
    wire_format : str
        A key of :data:`WIRE_FORMATS` (ignored when ``frame_spec`` is given).
    rate_hz : float
        Nominal frame rate, Hz (the simulated array streams at it).
    frame_spec : str or None
        A frame description file (TOML or JSON) to read the stream with, instead of a built-in format.
    format_options : tuple of (str, value)
        The built-in format's options (:data:`~vgyro_gui.acquisition.format_options.OPTIONS`:
        gyros, columns, scale...), as ``vgyro record`` takes them; ignored with ``frame_spec``.
    """

    port: str | None
    settings: PortSettings = PortSettings()
    wire_format: str = "ascii"
    rate_hz: float = 100.0
    frame_spec: str | None = None
    format_options: tuple[tuple[str, Any], ...] = ()

    def make_format(self) -> WireFormat:
        """The wire format object (DataError naming the file and key for a bad description, or the
        option for a bad option)."""
        if self.frame_spec:
            return format_from_spec(self.frame_spec)
        _, name, extra = WIRE_FORMATS[self.wire_format]
        return build_format(name, dict(self.format_options), extra=extra)

    @property
    def format_name(self) -> str:
        """The protocol's name ("ascii", "binary" or "spec:NAME"), as a recording's sidecar stores it."""
        if self.frame_spec:
            return self.make_format().name
        return WIRE_FORMATS[self.wire_format][1]


class LiveSession:
    """A connected source: started by :meth:`start`, every thread stopped by :meth:`stop`.

    Parameters
    ----------
    choice : SourceChoice
        The port (or the simulated array) and how to read it.
    ring : RingBuffer, optional
        Where the frames go; a new buffer of ``capacity`` frames when None (benchmarks pass a
        pre-filled one, of as many channels as the format has gyros: else DataError).
    capacity : int
        Frames of a new ring buffer (default one hour at 100 Hz; ``vgyro record`` needs few).
    drop_backlog : bool
        Throw away what had queued before the port opened, counted apart
        (:meth:`~vgyro_gui.acquisition.serial_source.SerialSource.start`): the GUI's live view.
    """

    def __init__(
        self,
        choice: SourceChoice,
        ring: RingBuffer | None = None,
        capacity: int = DEFAULT_CAPACITY,
        drop_backlog: bool = False,
    ) -> None:
        self.choice = choice
        self.drop_backlog = drop_backlog
        self.fmt = choice.make_format()
        if ring is not None and ring.n_channels != self.fmt.n_gyros:
            raise DataError(
                f"{self.fmt.name}: {self.fmt.n_gyros} gyros per frame, the buffer given {ring.n_channels}"
            )
        self.ring = ring if ring is not None else RingBuffer(capacity, self.fmt.n_gyros)
        #: the format's other channels (acc, temp, mag: a frame description's, or the ASCII
        #: columns'), and their ring buffer (the same frames' times), None without any
        fmt = self.fmt
        aux = getattr(fmt, "aux_names", None) or getattr(fmt, "aux_columns", ())
        self.aux_names: tuple[str, ...] = tuple(aux)
        self.aux_ring = RingBuffer(self.ring.capacity, len(self.aux_names)) if self.aux_names else None
        self.device: SimulatedDevice | None = None
        self.source: SerialSource | None = None
        self._recorder: Recorder | None = None
        self._recorded_frames = 0
        self._lock = threading.Lock()  # a block goes to the recorder whole, or not at all
        self._gate: Callable[[FrameBlock], FrameBlock | None] | None = None

    @property
    def port(self) -> str:
        """The path being read (the simulated device's pseudo-terminal link for the simulated array)."""
        if self.device is not None:
            return self.device.port
        return self.choice.port or ""

    def start(
        self,
        recorder: Recorder | None = None,
        gate: Callable[[FrameBlock], FrameBlock | None] | None = None,
    ) -> None:
        """Start the simulated device (if any) and the reader; frames go to ``recorder`` from the first.

        ``gate`` (reader thread) gives the part of each block to record, or None for nothing
        (``vgyro record`` keeps the frames of its ``--seconds`` with it).

        Raises
        ------
        DeviceError
            When the port cannot be opened; nothing is left running.
        """
        self._recorder, self._gate = recorder, gate
        if self.choice.port is None:
            # imported here: the simulator's numerics (scipy.signal) would slow ``vgyro record``'s start
            from vgyro_gui.acquisition.simulated_device import SimulatedDevice

            self.device = SimulatedDevice(self.fmt, rate_hz=self.choice.rate_hz).start()
        # a real port is drained by a process of its own (``port_drain``): a busy or starved window
        # costs no frame; the built-in array's device writes from this process, which gains nothing
        self.source = SerialSource(
            self.port, self.choice.settings, self.fmt, self.ring, self._dispatch,
            rate_hz=self.choice.rate_hz, drop_backlog=self.drop_backlog, aux_ring=self.aux_ring,
            drain=self.choice.port is not None,
        )  # fmt: skip
        try:
            self.source.start()
        except DeviceError:
            self.source = None
            self.stop()
            raise

    def stop(self) -> None:
        """Stop the reader, then the device; the recorder is closed by :meth:`stop_recording`."""
        if self.source is not None:
            self.source.stop()
        if self.device is not None:
            self.device.stop()

    def stats(self) -> SourceStats | None:
        """The reader's counters (None before it started)."""
        return None if self.source is None else self.source.stats

    # -- recording ------------------------------------------------------------------------------

    @property
    def recorder(self) -> Recorder | None:
        """The recorder the frames go to, if any."""
        return self._recorder

    @property
    def recorded_frames(self) -> int:
        """Frames handed to the current (or last) recorder."""
        return self._recorded_frames

    def new_recorder(self, path: str | Path, force: bool) -> Recorder:
        """A :class:`Recorder` for this source's format and settings (raises ``DataError``)."""
        return make_recorder(self.choice, path, force, self.port)

    def attach(self, recorder: Recorder) -> None:
        """Send every block from now on to ``recorder`` as well."""
        with self._lock:
            self._recorder = recorder
            self._recorded_frames = 0

    def detach(self) -> Recorder | None:
        """Stop sending blocks to the recorder and return it (closing it is the caller's job)."""
        self.update_recorder_counters()
        with self._lock:
            recorder, self._recorder = self._recorder, None
        return recorder

    def update_recorder_counters(self) -> None:
        """Store the reader's error, reconnection and time-base counters in the recording's sidecar
        (``counter_glitches``, ``intruders``, ``device_time_rejected``: see
        :mod:`vgyro_gui.acquisition.time_base`; ``lost_bytes``, ``reader_restarts``: see
        :mod:`vgyro_gui.acquisition.port_drain`)."""
        recorder = self._recorder
        if recorder is not None and self.source is not None:
            stats = self.source.stats
            recorder.update_counters(
                parse_errors=stats.parse_errors,
                checksum_errors=stats.checksum_errors,
                reconnects=stats.reconnects,
                counter_glitches=stats.glitches,
                intruders=stats.intruders,
                device_time_rejected=stats.device_time_rejected,
                lost_bytes=stats.lost_bytes,
                reader_restarts=stats.reader_restarts,
            )

    def _dispatch(self, block: FrameBlock) -> None:
        """Reader thread: hand a block to the recorder (a queue put; never blocks on the disk)."""
        with self._lock:
            if self._recorder is not None:
                if self._gate is not None and (block := self._gate(block)) is None:
                    return
                self._recorder.submit(block)
                self._recorded_frames += len(block)

    def recording_from_ring(self) -> Recording | None:
        """The frames held in the ring buffer as a :class:`Recording` (None with fewer than 2)."""
        span = self.ring.snapshot()
        if len(span.t) < 2:
            return None
        names = gyro_names(self.fmt)
        return Recording(
            None, span.t, span.rates, names, self.choice.rate_hz, span.host_t, span.seq,
            find_gaps(span.t, span.seq, 1.0 / self.choice.rate_hz),
        )  # fmt: skip


def make_recorder(choice: SourceChoice, path: str | Path, force: bool, port: str | None) -> Recorder:
    """A recorder for ``choice`` writing ``path`` (``force``: replace an existing file)."""
    fmt = choice.make_format()
    return Recorder(
        path, fmt.n_gyros, choice.rate_hz, fmt.name, choice.settings, force=force, port=port,
        gyro_names=gyro_names(fmt), aux_names=getattr(fmt, "aux_names", ()),
    )  # fmt: skip


class LiveHistory:
    """The frames the GUI shows: contiguous arrays, appended at the end, the oldest dropped.

    Parameters
    ----------
    capacity : int
        Frames kept (the ring buffer's capacity).
    n_channels : int
        Gyros.

    Notes
    -----
    Storage is twice the capacity, so appending is a copy of the new frames only and the held
    frames are always one slice; when the end is reached the last ``capacity`` frames move to
    the front (once per ``capacity`` frames).
    """

    def __init__(self, capacity: int, n_channels: int) -> None:
        self.capacity = int(capacity)
        self._t = np.empty(2 * self.capacity)
        self._host_t = np.empty(2 * self.capacity)
        self._rates = np.empty((2 * self.capacity, n_channels))
        self._start = 0
        self._stop = 0
        self._sums = BlockSums(n_channels)
        self.next_index = 0  # the ring buffer's total index of the next frame to pull
        self.appended = 0
        """Frames appended since the history was made (a clear does not reset it): the frames held
        are numbered ``appended - len(self)`` .. ``appended - 1``, oldest first, for good."""

    def __len__(self) -> int:
        return self._stop - self._start

    def clear(self) -> None:
        """Forget the frames held (the ring buffer and any recording keep theirs)."""
        self._start = self._stop = 0
        self._sums.reset()

    def pull(self, ring: RingBuffer) -> tuple[np.ndarray, np.ndarray]:
        """Append the frames written to ``ring`` since the last pull; returns them (t, rates)."""
        chunk = ring.since(self.next_index)
        self.next_index = chunk.stop
        t, host_t, rates = chunk.span.t, chunk.span.host_t, chunk.span.rates
        k = min(len(t), self.capacity)
        if k:
            if self._stop + k > len(self._t):
                keep = min(len(self), self.capacity - k)
                for a in (self._t, self._host_t, self._rates):
                    a[:keep] = a[self._stop - keep : self._stop]
                self._start, self._stop = 0, keep
                self._sums.reset()
            for a, new in ((self._t, t), (self._host_t, host_t), (self._rates, rates)):
                a[self._stop : self._stop + k] = new[len(t) - k :]
            self._stop += k
            self._start = max(self._start, self._stop - self.capacity)
            self.appended += k
        return t, rates

    @property
    def t(self) -> np.ndarray:
        """Times, s (a view: valid until the next :meth:`pull`)."""
        return self._t[self._start : self._stop]

    @property
    def host_t(self) -> np.ndarray:
        """Host arrival times, s (a view)."""
        return self._host_t[self._start : self._stop]

    @property
    def rates(self) -> np.ndarray:
        """Rates, deg/s, shape (N, n) (a view)."""
        return self._rates[self._start : self._stop]

    def stats(self, window: slice) -> tuple[int, np.ndarray, np.ndarray]:
        """(frames, mean, 1-sigma) per channel of the held frames ``window`` (a slice of them, as
        :meth:`window` gives), deg/s; NaN below 2 frames. From block sums (:mod:`.block_sums`): cheap
        for a long window."""
        start, stop, _ = window.indices(len(self))
        return self._sums.stats(self._rates, self._start + start, self._start + max(start, stop))

    def window(self, t0: float, t1: float) -> slice:
        """The slice of the held frames with ``t0 <= t <= t1``."""
        t = self.t
        return slice(int(np.searchsorted(t, t0, "left")), int(np.searchsorted(t, t1, "right")))
