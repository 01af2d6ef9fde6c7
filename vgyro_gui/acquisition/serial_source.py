"""The serial reader: pyserial on a thread of its own, frames into a ring buffer, auto-reconnect.

One :class:`SerialSource` per port. Its thread reads whatever bytes have arrived (at most every
:data:`READ_INTERVAL_S`: at 1 kHz ten frames a read, so that the reader's fixed cost per read and its
GIL hand-overs do not grow with the frame rate), stamps them with
``time.monotonic()``, parses them incrementally, unwraps the sequence counter, writes the frames into
a :class:`~vgyro_gui.acquisition.ring_buffer.RingBuffer` and hands them to ``on_frames`` (the
recorder's queue). It never touches a GUI: the GUI snapshots the ring buffer from its own timer.

When the port vanishes (a read fails, or the device path disappears), the state goes to
``"reconnecting"``, the port is tried again every ``retry_interval_s``, and the interruption is
recorded (:class:`~vgyro_gui.acquisition.ring_buffer.ReconnectGap`) on the first frame after it.

With ``drain=True`` (:class:`~vgyro_gui.acquisition.live_session.LiveSession` on a real port: the
GUI and ``vgyro record``) the port is opened and read by a child process of its own
(:class:`~vgyro_gui.acquisition.port_drain.PortDrain`) that copies the raw bytes, with their arrival
times, into a shared-memory ring; this thread takes them from there every :data:`READ_INTERVAL_S`
and parses them as it would the port's, so a window whose process gets little CPU, or a reader that
waits on the GIL, no longer loses frames until minutes of them are waiting. The ring's overruns and
the child's death are counted (:attr:`SourceStats.lost_bytes`, :attr:`SourceStats.reader_restarts`)
and said (:attr:`SerialSource.problem`); a dead child is replaced.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Callable

import numpy as np
import serial

from vgyro_gui.acquisition.port_drain import (
    BYTES_AFTER_LOSS,
    CATCH_UP_BYTES,
    PORT_LOST,
    PORT_OPENED,
    RING_BYTES,
    PortDrain,
    Record,
    close_port,
    flush_input,
    open_port,
    reason,
)
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import Frame, WireFormat, make_parser
from vgyro_gui.acquisition.ring_buffer import FrameBlock, RingBuffer
from vgyro_gui.acquisition.source_stats import LinkDiagnosis, SourceStats
from vgyro_gui.acquisition.time_base import Placed, TimeBase
from vgyro_gui.errors import DeviceError

#: reads at most this often, s: a read costs the reader some 0.3 ms of Python whatever it brings
#: (the parse, the time base, the ring buffer, the recorder's block), so at 1 kHz a read per frame
#: took a fifth of a core and a GIL hand-over per frame (each one a wait of up to the interpreter's
#: 5 ms switch interval while the GUI thread paints). Reading every 10 ms brings ten frames at once
#: at 1 kHz and still every frame at 100 Hz; it is a third of the plots' 33 ms tick (never seen) and
#: far below what the kernel holds for a reader that is late (4 KiB in the tty's line buffer, ~40 ms
#: of the 106-byte MIMU4444 packets at 1 kHz, plus its 64 KiB of flip buffers: ~0.6 s more).
READ_INTERVAL_S = 0.01
#: window over which the frame rate is measured, s
RATE_WINDOW_S = 2.0
#: bytes arriving with no valid frame for this long means a wrong format or baud rate, s
NO_FRAMES_S = 2.0
#: with ``drop_backlog``, the reads after connecting are held until those of the last
#: :data:`BACKLOG_WINDOW_S` bring no more frames than this many times what the rate brings in that
#: time (plus :data:`BACKLOG_SLACK_FRAMES`); the reads that leave the window before are a backlog
#: the device or the link had queued (a device streaming to a closed port sends its buffer at once,
#: at thousands of Hz). Twice, so that a read stalled by a busy machine, which finds its frames
#: waiting, is not taken for one. A stream at its rate from the start loses nothing (its first
#: reads are held a quarter of a second).
BACKLOG_FACTOR = 2.0
BACKLOG_SLACK_FRAMES = 2
BACKLOG_WINDOW_S = 0.25

#: the raw tap keeps the last this many bytes received
TAP_BYTES = 4096

STATES = ("connecting", "connected", "reconnecting", "stopped")


class SerialSource:
    """Reads frames from ``port`` on a background thread.

    Parameters
    ----------
    port : str
        Device path (``/dev/ttyACM0``, a pseudo-terminal, ``COM3``) or a pyserial URL.
    settings : PortSettings
        Baud rate, framing and flow control.
    fmt : wire format
        An ``AsciiFormat``, ``BinaryFormat`` or ``SpecFormat`` from :mod:`vgyro_gui.acquisition.protocol`.
    ring : RingBuffer, optional
        Where frames go; one of a default capacity (one hour at 100 Hz) is made when None.
    on_frames : callable, optional
        Called from the reader thread with each :class:`FrameBlock` (keep it cheap: queue it).
    rate_hz : float
        Nominal frame rate, Hz: the ring buffer's ``t`` is the unwrapped sequence slot over it (unless
        the frames carry the device's time), and it bridges long interruptions (see Notes).
    retry_interval_s : float
        Time between attempts to reopen a vanished port, s.
    drop_backlog : bool
        Throw away what had queued before the port opened (see :meth:`start`): the GUI's live view
        does; ``vgyro record`` does not (a replay as fast as the port takes it is a recording too).
    aux_ring : RingBuffer, optional
        Where the frames' other channels go (a frame description's acc / temp / mag, in its order:
        as many channels as the format has), with the same times as ``ring``; the GUI plots them.
    drain : bool
        Open and read the port in a process of its own (:mod:`~vgyro_gui.acquisition.port_drain`),
        parsing its bytes here; False: pyserial on this thread.
    drain_bytes : int, optional
        That process's shared ring, bytes (default :data:`~vgyro_gui.acquisition.port_drain.RING_BYTES`).

    Notes
    -----
    Each frame's slot and time come from :class:`~vgyro_gui.acquisition.time_base.TimeBase`: its
    counter (or clock) while that agrees with host time, host time where they disagree. Across an
    interruption longer than the counter can span, the step is the one congruent with the counter that
    best matches the host time elapsed, so long outages still show as a jump of the right size.
    """

    def __init__(
        self,
        port: str,
        settings: PortSettings,
        fmt: WireFormat,
        ring: RingBuffer | None = None,
        on_frames: Callable[[FrameBlock], None] | None = None,
        *,
        rate_hz: float = 100.0,
        retry_interval_s: float = 1.0,
        drop_backlog: bool = False,
        aux_ring: RingBuffer | None = None,
        drain: bool = False,
        drain_bytes: int | None = None,
    ) -> None:
        self.port = port
        self.settings = settings
        self.fmt = fmt
        self.ring = ring if ring is not None else RingBuffer(n_channels=fmt.n_gyros)
        if self.ring.n_channels != fmt.n_gyros:  # the reader thread could not write a frame
            raise ValueError(
                f"the ring buffer holds {self.ring.n_channels} channels, {fmt.name} frames {fmt.n_gyros}"
            )
        self.on_frames = on_frames
        self.aux_ring = aux_ring
        self.rate_hz = float(rate_hz)
        self.retry_interval_s = float(retry_interval_s)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._serial: serial.Serial | None = None
        self._parser = make_parser(fmt)
        self._closed_parsers_stats = (0, 0)  # parse and checksum errors of parsers replaced on reconnect
        self._time = TimeBase(fmt.seq_modulus, self.rate_hz)
        self._state = "connecting"
        self._reconnects = 0
        self._reads: deque[tuple[float, int]] = deque()
        # diagnosis: bytes in, when bytes and frames last came, the raw tap (see diagnosis, raw_tail)
        self._bytes_received = 0
        self._flushed_bytes = 0
        self._backlog_frames = 0
        self._drop_backlog = bool(drop_backlog)
        self._opened_t: float | None = None  # when the port opened (drop_backlog); None once live
        self._pending: deque[tuple[float, list[Frame]]] = deque()  # reads held until live
        self._closed_discarded = 0
        self._first_bytes_t: float | None = None
        self._last_bytes_t: float | None = None
        self._last_frame_t: float | None = None
        self._tap = bytearray()
        self._tap_lock = threading.Lock()
        self._drain_wanted = bool(drain)
        self._drain_bytes = RING_BYTES if drain_bytes is None else int(drain_bytes)
        self._drain: PortDrain | None = None
        self._lost_bytes = 0  # of the drains replaced
        self._reader_restarts = 0
        #: the last trouble of the process reading the port (its death), one line; None without any
        self.problem: str | None = None

    # -- control ------------------------------------------------------------------------------------

    def start(self) -> None:
        """Open the port (raising :class:`DeviceError` if it cannot be), then start reading.

        With ``drop_backlog``, what queued before the port was opened (a device streaming into a
        closed port, a pseudo-terminal's buffer) is old: read, it came as one burst at thousands of
        Hz, with the frames its full buffer had lost counted as drops (2,221 of them after a connect). What
        the port holds is thrown away unread (:attr:`SourceStats.flushed_bytes`), and so are the frames
        that come faster than the rate can bring them (:data:`BACKLOG_FACTOR`: what the device had
        queued on its side), counted apart (:attr:`SourceStats.backlog_frames`); the first frame
        at the rate starts the stream (its sequence numbers, its time 0). A reconnection keeps its
        backlog: those frames bridge the interruption.
        """
        if self._thread is not None:
            raise RuntimeError("SerialSource.start() called twice")
        if self._drain_wanted:
            self._start_drain()
        if not self._drain_wanted:
            self._serial = self._open()
            if self._drop_backlog:
                self._flushed_bytes = flush_input(self._serial)
                self._opened_t = time.monotonic()
        self._state = "connected"
        run = self._run_drained if self._drain_wanted else self._run
        self._thread = threading.Thread(target=run, name=f"serial {self.port}", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        """Ask the thread to stop, wait for it and close the port."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        if self._drain is not None:
            drain, self._drain = self._drain, None
            self._replay(drain.stop())  # what came before the child stopped
            self._lost_bytes += drain.lost_bytes
        self._deliver(self._time.release(time.monotonic(), final=True))
        self._close()
        self._state = "stopped"

    def __enter__(self) -> SerialSource:
        self.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    @property
    def state(self) -> str:
        """ "connecting", "connected", "reconnecting" or "stopped"."""
        return self._state

    @property
    def stats(self) -> SourceStats:
        """The counters now (safe from any thread; the numbers may be a read behind)."""
        parser_stats = self._parser.stats
        closed_parse, closed_checksum = self._closed_parsers_stats
        return SourceStats(
            state=self._state,
            frames=self._time.counter.frames,
            dropped=self._time.dropped,
            parse_errors=closed_parse + parser_stats.parse_errors,
            checksum_errors=closed_checksum + parser_stats.checksum_errors,
            reconnects=self._reconnects,
            rate_hz=self._measured_rate(),
            gaps=tuple(self._time.gaps),
            glitches=self._time.glitches,
            intruders=self._time.intruders,
            device_time_rejected=self._time.device_time_rejected,
            flushed_bytes=self._flushed_bytes,
            backlog_frames=self._backlog_frames,
            lost_bytes=self._lost_bytes + (0 if (drain := self._drain) is None else drain.lost_bytes),
            reader_restarts=self._reader_restarts,
        )

    @property
    def drain_pid(self) -> int | None:
        """The process id of the child reading the port (``drain``), None without one."""
        drain = self._drain
        return None if drain is None else drain.pid

    def diagnosis(self, now: float | None = None) -> LinkDiagnosis:
        """Bytes versus valid frames (``now``: ``time.monotonic()`` by default); any thread."""
        now = time.monotonic() if now is None else now
        parser = self._parser
        consumed = self._bytes_received - parser.pending
        discarded = self._closed_discarded + parser.stats.bytes_discarded
        share = None if consumed <= 0 else max(0.0, 1.0 - discarded / consumed)
        last_bytes, last_frame = self._last_bytes_t, self._last_frame_t
        since_bytes = None if last_bytes is None else now - last_bytes
        since_frame = None if last_frame is None else now - last_frame
        reference = last_frame if last_frame is not None else self._first_bytes_t
        silent_frames = reference is not None and now - reference >= NO_FRAMES_S
        junk = since_bytes is not None and since_bytes < NO_FRAMES_S and silent_frames
        return LinkDiagnosis(self._bytes_received, share, since_bytes, since_frame, junk)

    def raw_tail(self) -> tuple[bytes, int]:
        """The last :data:`TAP_BYTES` bytes received, and the total received (to spot what is new)."""
        with self._tap_lock:
            return bytes(self._tap), self._bytes_received

    def send(self, data: bytes) -> None:
        """Write ``data`` to the device (a start command...); DeviceError if the port is not open."""
        if self._drain_wanted:
            drain = self._drain
            if drain is None:
                raise DeviceError(f"{self.port}: not connected: nothing was sent")
            drain.send(data)
            return
        port = self._serial
        if port is None:
            raise DeviceError(f"{self.port}: not connected: nothing was sent")
        try:
            port.write(data)
        except (serial.SerialException, OSError) as exc:
            raise DeviceError(f"{self.port}: cannot write to the device: {reason(exc)}") from None

    def _note_bytes(self, data: bytes, host_t: float) -> None:
        self._bytes_received += len(data)
        if self._first_bytes_t is None:
            self._first_bytes_t = host_t
        self._last_bytes_t = host_t
        with self._tap_lock:
            self._tap += data
            del self._tap[:-TAP_BYTES]

    # -- the reader thread ------------------------------------------------------------------------------

    def _open(self) -> serial.Serial:
        try:
            return open_port(self.port, self.settings.serial_kwargs())
        except (serial.SerialException, OSError, ValueError) as exc:
            raise DeviceError(f"{self.port}: cannot open the serial port: {reason(exc)}") from None

    def _close(self) -> None:
        if self._serial is not None:
            close_port(self._serial)
            self._serial = None

    def _run(self) -> None:
        next_read = 0.0  # monotonic time of the next read (READ_INTERVAL_S after the last one)
        while not self._stop.is_set():
            if self._serial is None and not self._reopen():
                self._stop.wait(self.retry_interval_s)
                continue
            assert self._serial is not None
            delay = next_read - time.monotonic()
            if delay > 0 and self._stop.wait(delay):
                break
            try:
                data = self._serial.read(max(1, self._serial.in_waiting))
            except (serial.SerialException, OSError):
                self._lost()
                continue
            host_t = time.monotonic()
            next_read = host_t + (0.0 if len(data) >= CATCH_UP_BYTES else READ_INTERVAL_S)
            if data:
                self._handle(data, host_t)
                continue
            if self._opened_t is not None:  # a quiet line: what was held may start the stream now
                for read_t, read in self._settle(host_t):
                    self._take(read, read_t)
            self._deliver(self._time.release(host_t))
            if self.port.startswith("/") and not os.path.exists(self.port):
                self._lost()

    # -- the reader thread, the port drained by a process of its own -----------------------------------

    def _new_drain(self, flush: bool) -> PortDrain:
        return PortDrain(
            self.port, self.settings.serial_kwargs(), flush=flush, capacity=self._drain_bytes,
            retry_interval_s=self.retry_interval_s,
        )  # fmt: skip

    def _start_drain(self) -> None:
        """The child started on the port (DeviceError if it cannot open it); where no shared memory
        can be made, the port is read on this process's thread instead, and :attr:`problem` says so."""
        drain = self._new_drain(flush=self._drop_backlog)
        try:
            opened_t, flushed = drain.start()
        except OSError as exc:
            self._drain_wanted = False
            self.problem = (
                f"{self.port}: read without a process of its own ({reason(exc)}): frames may be lost "
                "while the machine is busy"
            )
            return
        self._drain = drain
        if self._drop_backlog:
            self._flushed_bytes, self._opened_t = flushed, opened_t

    def _run_drained(self) -> None:
        while not self._stop.wait(READ_INTERVAL_S):
            drain = self._drain
            if drain is None:  # its replacement could not open the port: try again
                self._restart_drain()
                continue
            records = drain.take()
            if not records and not drain.alive and not self._stop.is_set():
                self._drain_died(drain)
                continue
            self._replay(records)

    def _replay(self, records: list[Record]) -> None:
        """Handle the drain's records as the port's reads: bytes within :data:`READ_INTERVAL_S` of
        each other as one read (stamped with the last one's arrival), a fresh parser after bytes the
        ring had no room for, the port's loss and return as :meth:`_run` sees them."""
        batch: list[bytes] = []
        first_t = last_t = 0.0
        for kind, host_t, data in records:
            if batch and (kind != BYTES_AFTER_LOSS and data and host_t - first_t <= READ_INTERVAL_S):
                batch.append(data)
                last_t = host_t
                continue
            if batch:
                self._handle(b"".join(batch), last_t)
                batch = []
            if kind == PORT_LOST:
                self._lost()
            elif kind == PORT_OPENED:
                self._reconnects += 1
                self._state = "connected"
            elif data:
                if kind == BYTES_AFTER_LOSS:  # no frame spliced from both sides of the hole
                    self._parser.resync()
                batch, first_t, last_t = [data], host_t, host_t
        if batch:
            self._handle(b"".join(batch), last_t)
        elif not records:  # a quiet line, as an empty read in :meth:`_run`
            now = time.monotonic()
            if self._opened_t is not None:
                for read_t, read in self._settle(now):
                    self._take(read, read_t)
            self._deliver(self._time.release(now))

    def _drain_died(self, drain: PortDrain) -> None:
        """The child reading the port ended by itself: said, counted, a gap, and a new child."""
        self._reader_restarts += 1
        self.problem = (
            f"{self.port}: the process reading the port stopped (exit status {drain.exitcode}); "
            "a new one was started, the frames in between are lost"
        )
        self._replay(drain.stop())
        self._lost_bytes += drain.lost_bytes
        self._drain = None
        self._lost()
        self._restart_drain()

    def _restart_drain(self) -> None:
        drain = self._new_drain(flush=False)  # a reconnection keeps its backlog (see start)
        try:
            drain.start()
        except (DeviceError, OSError):
            self._stop.wait(self.retry_interval_s)
            return
        self._drain = drain
        self._reconnects += 1
        self._state = "connected"

    def _lost(self) -> None:
        """The port vanished: close it, keep the counters, start retrying."""
        self._close()
        self._state = "reconnecting"
        self._deliver(self._time.outage())
        old, self._parser = self._parser, make_parser(self.fmt)  # bytes cut off by the loss are not a frame
        self._closed_discarded += old.stats.bytes_discarded + old.pending
        closed_parse, closed_checksum = self._closed_parsers_stats
        self._closed_parsers_stats = (
            closed_parse + old.stats.parse_errors,
            closed_checksum + old.stats.checksum_errors,
        )

    def _reopen(self) -> bool:
        try:
            self._serial = self._open()
        except DeviceError:
            return False
        self._reconnects += 1
        self._state = "connected"
        return True

    def _handle(self, data: bytes, host_t: float) -> None:
        self._note_bytes(data, host_t)
        frames: list[Frame] = self._parser.feed(data)
        if self._opened_t is None:
            self._take(frames, host_t)
            return
        if frames:
            self._pending.append((host_t, frames))
        for read_t, read in self._settle(host_t):
            self._take(read, read_t)

    def _settle(self, host_t: float) -> list[tuple[float, list[Frame]]]:
        """After connecting with ``drop_backlog``: the reads held (host time, frames) that start the
        live stream, once the last :data:`BACKLOG_WINDOW_S` brought frames at the rate or slower;
        reads held longer than that meanwhile are the backlog (counted, dropped)."""
        pending = self._pending
        while pending and pending[0][0] < host_t - BACKLOG_WINDOW_S:
            self._backlog_frames += len(pending.popleft()[1])
        due = BACKLOG_FACTOR * self.rate_hz * BACKLOG_WINDOW_S + BACKLOG_SLACK_FRAMES
        assert self._opened_t is not None
        if host_t - self._opened_t < BACKLOG_WINDOW_S or sum(len(f) for _, f in pending) > due:
            return []
        self._opened_t = None  # live from now on
        released = list(pending)
        pending.clear()
        return released

    def _take(self, frames: list[Frame], host_t: float) -> None:
        """Count a read's ``frames`` (arrived at ``host_t``) and write them to the ring buffer."""
        self._reads.append((host_t, len(frames)))
        while self._reads and self._reads[0][0] < host_t - RATE_WINDOW_S:
            self._reads.popleft()
        if not frames:
            return
        self._last_frame_t = host_t
        self._deliver(self._time.feed(frames, host_t))

    def _deliver(self, placed: list[Placed]) -> None:
        """Frames placed in time: into the ring buffer and, in blocks cut at each gap, to ``on_frames``."""
        if not placed:
            return
        count = len(placed)
        index = np.array([p.index for p in placed], dtype=np.int64)
        t = np.array([p.t for p in placed], dtype=float)
        host = np.array([p.host_t for p in placed], dtype=float)
        rates = np.array([p.frame.rates for p in placed], dtype=float)
        self.ring.write(t, host, index, rates)
        frames = [p.frame for p in placed]
        want_aux = self.on_frames is not None or self.aux_ring is not None
        aux = np.array([f.aux for f in frames], dtype=float) if want_aux and frames[0].aux else None
        if self.aux_ring is not None and aux is not None and aux.shape[1] == self.aux_ring.n_channels:
            self.aux_ring.write(t, host, index, aux)
        if self.on_frames is None:
            return
        with_device_t = all(f.device_t is not None for f in frames)
        device_t = np.array([f.device_t for f in frames], dtype=float) if with_device_t else None
        bounds = [0, *(i for i, p in enumerate(placed) if p.gap is not None and i > 0), count]
        for start, stop in zip(bounds[:-1], bounds[1:]):
            part = slice(start, stop)
            self.on_frames(
                FrameBlock(
                    host[part], index[part], rates[part], None if device_t is None else device_t[part],
                    placed[start].gap, None if aux is None else aux[part], t[part],
                )
            )  # fmt: skip

    def _measured_rate(self) -> float:
        reads = list(self._reads)
        if len(reads) < 2 or reads[-1][0] <= reads[0][0]:
            return 0.0
        return sum(n for _, n in reads[1:]) / (reads[-1][0] - reads[0][0])
