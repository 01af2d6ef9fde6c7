"""The serial reader: pyserial on a thread of its own, frames into a ring buffer, auto-reconnect.

One :class:`SerialSource` per port. Its thread reads whatever bytes have arrived, stamps them with
``time.monotonic()``, parses them incrementally, unwraps the sequence counter, writes the frames into
a :class:`~vgyro_gui.acquisition.ring_buffer.RingBuffer` and hands them to ``on_frames`` (the
recorder's queue). It never touches a GUI: the GUI snapshots the ring buffer from its own timer.

When the port vanishes (a read fails, or the device path disappears), the state goes to
``"reconnecting"``, the port is tried again every ``retry_interval_s``, and the interruption is
recorded (:class:`~vgyro_gui.acquisition.ring_buffer.ReconnectGap`) on the first frame after it.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import serial

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import Frame, SequenceCounter, WireFormat, make_parser
from vgyro_gui.acquisition.ring_buffer import FrameBlock, ReconnectGap, RingBuffer
from vgyro_gui.errors import DeviceError

#: how long one read waits for bytes, s (also how quickly ``stop`` is noticed)
READ_TIMEOUT_S = 0.05
#: window over which the frame rate is measured, s
RATE_WINDOW_S = 2.0
#: host time between two frames this much longer than their sequence numbers show, s, is a silence
#: (the device stopped sending and its counter paused): the frames after it are placed by host time.
#: Reads are stamped to READ_TIMEOUT_S, and a busy machine delays a read by a few tenths of a second,
#: so a shorter silence of a paused counter is not told apart from a late read. A silence also needs
#: a read that found the line quiet (timed out empty) since the frame before: a reader that fell
#: behind (a stalled thread, with more backlog than one read takes) stamps its next reads late, but
#: finds bytes waiting at every read, and counting that as a silence would insert frames that were
#: never missing.
SILENCE_S = 1.0
#: how far (s) the step congruent with the counter may be from the host time elapsed and still be
#: taken as frames lost (the counter kept counting) rather than a restart of the counter
CONGRUENT_TOLERANCE_S = 0.3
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


@dataclass(frozen=True)
class SourceStats:
    """What a reader has seen since it started.

    Attributes
    ----------
    state : str
        "connecting", "connected", "reconnecting" or "stopped".
    frames : int
        Intact frames parsed.
    dropped : int
        Sequence numbers that never arrived intact (from the sequence counter, across reconnections).
    parse_errors, checksum_errors : int
        As counted by the wire-format parsers.
    reconnects : int
        Times the port came back after vanishing.
    rate_hz : float
        Frames per second over the last couple of seconds (0 before two reads).
    gaps : tuple of ReconnectGap
        The interruptions, in order.
    flushed_bytes, backlog_frames : int
        Bytes that had queued on the port before it was opened, thrown away unread, and frames that
        came in the backlog's burst right after (see :meth:`SerialSource.start`): neither frames,
        nor a rate, nor drops.
    """

    state: str
    frames: int
    dropped: int
    parse_errors: int
    checksum_errors: int
    reconnects: int
    rate_hz: float
    gaps: tuple[ReconnectGap, ...]
    flushed_bytes: int = 0
    backlog_frames: int = 0


@dataclass(frozen=True)
class LinkDiagnosis:
    """Whether the bytes that arrive are frames: for "connected, but nothing valid" (wrong format/baud).

    Attributes
    ----------
    bytes_received : int
        Bytes read from the port since the start.
    parsed_share : float or None
        Fraction of the bytes the parsers consumed that were part of a valid frame (None before any).
    since_bytes_s, since_frame_s : float or None
        Seconds since the last bytes and since the last valid frame arrived (None: never).
    no_valid_frames : bool
        Bytes arrived in the last :data:`NO_FRAMES_S` but no valid frame for that long.
    """

    bytes_received: int
    parsed_share: float | None
    since_bytes_s: float | None
    since_frame_s: float | None
    no_valid_frames: bool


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

    Notes
    -----
    Sequence numbers are unwrapped with :class:`SequenceCounter`. Across an interruption longer than
    the counter can span, the step is the one congruent with the counter that best matches the host
    time elapsed, so long outages still show as a jump of the right size.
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
        self._counter = SequenceCounter(fmt.seq_modulus)
        # unwrapped seq = counter index + offset: the first seq, plus steps bridged over long outages
        self._index_offset = 0
        self._extra_dropped = 0
        self._state = "connecting"
        self._reconnects = 0
        self._gaps: list[ReconnectGap] = []
        self._last: tuple[float, int] | None = None  # host_t, unwrapped index of the last frame
        self._previous: tuple[float, int] | None = None  # estimated arrival, index of the last frame
        self._pending_gap = False
        self._quiet = False  # a read timed out empty since the last frames (see SILENCE_S)
        self._first: tuple[int, float | None] | None = None  # index, device_t of the first frame
        # the device time continued across reconnections: raw + offset; the last frame's, and its arrival
        self._device_offset = 0.0
        self._last_device_t: float | None = None
        self._last_device_host_t = 0.0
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
        self._serial = self._open()
        if self._drop_backlog:
            self._flushed_bytes = _flush_input(self._serial)
            self._opened_t = time.monotonic()
        self._state = "connected"
        self._thread = threading.Thread(target=self._run, name=f"serial {self.port}", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        """Ask the thread to stop, wait for it and close the port."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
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
            frames=self._counter.frames,
            dropped=self._counter.dropped + self._extra_dropped,
            parse_errors=closed_parse + parser_stats.parse_errors,
            checksum_errors=closed_checksum + parser_stats.checksum_errors,
            reconnects=self._reconnects,
            rate_hz=self._measured_rate(),
            gaps=tuple(self._gaps),
            flushed_bytes=self._flushed_bytes,
            backlog_frames=self._backlog_frames,
        )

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
        port = self._serial
        if port is None:
            raise DeviceError(f"{self.port}: not connected: nothing was sent")
        try:
            port.write(data)
        except (serial.SerialException, OSError) as exc:
            raise DeviceError(f"{self.port}: cannot write to the device: {_reason(exc)}") from None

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
            return serial.Serial(
                self.port, timeout=READ_TIMEOUT_S, exclusive=True, **self.settings.serial_kwargs()
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise DeviceError(f"{self.port}: cannot open the serial port: {_reason(exc)}") from None

    def _close(self) -> None:
        if self._serial is not None:
            try:
                self._serial.close()
            except (serial.SerialException, OSError):
                pass  # the device is already gone: nothing left to release
            self._serial = None

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._serial is None and not self._reopen():
                self._stop.wait(self.retry_interval_s)
                continue
            assert self._serial is not None
            try:
                data = self._serial.read(max(1, self._serial.in_waiting))
            except (serial.SerialException, OSError):
                self._lost()
                continue
            host_t = time.monotonic()
            if data:
                self._handle(data, host_t)
                continue
            if self._opened_t is not None:  # a quiet line: what was held may start the stream now
                for read_t, read in self._settle(host_t):
                    self._take(read, read_t)
            self._quiet = True
            if self.port.startswith("/") and not os.path.exists(self.port):
                self._lost()

    def _lost(self) -> None:
        """The port vanished: close it, keep the counters, start retrying."""
        self._close()
        self._state = "reconnecting"
        self._pending_gap = self._last is not None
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
        count = len(frames)
        index = np.empty(count, dtype=np.int64)
        breaks: dict[int, ReconnectGap] = {}
        for i, frame in enumerate(frames):
            arrival = host_t - (count - 1 - i) / self.rate_hz  # the frames of one read came at the rate
            if i == 0 and self._pending_gap and self._last is not None:
                breaks[0] = self._bridge_outage(frame.seq, host_t)
            elif self._counter.last_seq is None:
                self._index_offset = frame.seq  # unwrapped numbers start at the device's
                self._counter.update(frame.seq)
            else:
                gap = self._discontinuity(frame, arrival)
                if gap is not None:
                    breaks[i] = gap
            index[i] = self._counter.index + self._index_offset
            self._previous = (arrival, int(index[i]))
        self._quiet = False
        rates = np.array([frame.rates for frame in frames], dtype=float)
        with_device_t = all(f.device_t is not None for f in frames)
        device_t = self._device_time(frames, host_t, 0 in breaks) if with_device_t else None
        if self._first is None:
            self._first = (int(index[0]), None if device_t is None else float(device_t[0]))
        first_index, first_device_t = self._first
        if device_t is not None and first_device_t is not None:
            t = device_t - first_device_t
        else:
            t = (index - first_index) / self.rate_hz
        host = np.full(count, host_t)
        self.ring.write(t, host, index, rates)
        self._last = (host_t, int(index[-1]))
        want_aux = self.on_frames is not None or self.aux_ring is not None
        aux = np.array([frame.aux for frame in frames], dtype=float) if want_aux and frames[0].aux else None
        if self.aux_ring is not None and aux is not None and aux.shape[1] == self.aux_ring.n_channels:
            self.aux_ring.write(t, host, index, aux)
        if self.on_frames is not None:
            bounds = [0, *(i for i in sorted(breaks) if i > 0), count]
            for start, stop in zip(bounds[:-1], bounds[1:]):
                part = slice(start, stop)
                self.on_frames(
                    FrameBlock(
                        host[part], index[part], rates[part],
                        None if device_t is None else device_t[part], breaks.get(start),
                        None if aux is None else aux[part],
                    )
                )  # fmt: skip

    def _device_time(self, frames: list[Frame], host_t: float, after_outage: bool) -> np.ndarray:
        """The frames' device times, s, continued across interruptions by the host clock.

        A new parser after a reconnection unwraps the device clock from scratch, and a device that
        restarted counts from zero: either way the clock's own value no longer continues the time
        before. So after a reconnection, and wherever the device time steps back, the time goes on
        from the last frame's by the host time elapsed (a gap in ``t``, as for a silence; the
        reconnection's gap is in :attr:`SourceStats.gaps`); never restarted, never spliced.
        """
        raw = np.array([f.device_t for f in frames], dtype=float)
        count = len(raw)
        arrival = host_t - (count - 1 - np.arange(count)) / self.rate_hz  # as for the sequence slots
        out = raw + self._device_offset
        resumed = [0] if after_outage and self._last_device_t is not None else []
        previous = self._last_device_t
        steps_back = np.flatnonzero(np.diff(out, prepend=-np.inf if previous is None else previous) < 0)
        for i in sorted({*resumed, *steps_back.tolist()}):
            before_t, before_host = (
                (out[i - 1], arrival[i - 1]) if i else (previous, self._last_device_host_t)
            )
            self._device_offset = before_t + max(arrival[i] - before_host, 1.0 / self.rate_hz) - raw[i]
            out[i:] = raw[i:] + self._device_offset
        self._last_device_t, self._last_device_host_t = float(out[-1]), float(arrival[-1])
        return out

    def _discontinuity(self, frame: Frame, arrival: float) -> ReconnectGap | None:
        """Count ``frame``; when its counter restarted, jumped further than it can tell, or came after a
        silence (:data:`SILENCE_S`), step the unwrapped numbers by the host time elapsed instead, and
        return the gap."""
        assert self._previous is not None and self._counter.last_seq is not None
        previous_arrival, previous_index = self._previous
        restarts, last_seq = self._counter.restarts, self._counter.last_seq
        self._counter.update(frame.seq)
        counted = self._counter.index + self._index_offset - previous_index
        elapsed = (arrival - previous_arrival) * self.rate_hz  # frames due in the host time elapsed
        if self._counter.restarts > restarts:
            modulus = self._counter.modulus
            d = (frame.seq - last_seq) % modulus
            congruent = d + modulus * round((elapsed - d) / modulus)
            if congruent >= 1 and abs(congruent - elapsed) <= CONGRUENT_TOLERANCE_S * self.rate_hz:
                step, reason = congruent, "lost"
            else:
                step, reason = max(1, round(elapsed)), "restart"
        elif frame.device_t is None and self._quiet and elapsed - counted > SILENCE_S * self.rate_hz:
            step, reason = round(elapsed), "silence"
        else:
            return None
        self._index_offset += step - counted
        self._extra_dropped += step - counted
        gap = ReconnectGap(
            previous_arrival, arrival, previous_index, self._counter.index + self._index_offset, reason
        )
        self._gaps.append(gap)
        return gap

    def _bridge_outage(self, seq: int, host_t: float) -> ReconnectGap:
        """Count the first frame after an interruption, choosing the counter step (the one congruent
        with the sequence numbers) that best matches the host time elapsed; record the gap. A device
        that restarted meanwhile (no congruent step near the host time) is placed by host time."""
        assert self._last is not None and self._counter.last_seq is not None
        last_host_t, last_index = self._last
        modulus = self._counter.modulus
        d = (seq - self._counter.last_seq) % modulus
        self._counter.update(seq)
        counted = self._counter.index + self._index_offset - last_index
        elapsed = (host_t - last_host_t) * self.rate_hz
        step = d + modulus * round((elapsed - d) / modulus)
        if step < 1 or abs(step - elapsed) > CONGRUENT_TOLERANCE_S * self.rate_hz:
            step = max(1, round(elapsed))
        if step > counted:
            self._index_offset += step - counted
            self._extra_dropped += step - counted
        self._pending_gap = False
        gap = ReconnectGap(last_host_t, host_t, last_index, self._counter.index + self._index_offset)
        self._gaps.append(gap)
        return gap

    def _measured_rate(self) -> float:
        reads = list(self._reads)
        if len(reads) < 2 or reads[-1][0] <= reads[0][0]:
            return 0.0
        return sum(n for _, n in reads[1:]) / (reads[-1][0] - reads[0][0])


def _flush_input(port: serial.Serial) -> int:
    """Throw away the bytes waiting on ``port``; how many there were (0 when it cannot tell)."""
    try:
        waiting = int(port.in_waiting)
        port.reset_input_buffer()
    except (serial.SerialException, OSError, AttributeError):
        return 0  # a port (or URL handler) that cannot flush: its first reads carry the backlog
    return waiting


def _reason(exc: BaseException) -> str:
    """The OS's words for why a port would not open (pyserial wraps them in its own message)."""
    for err in (exc.__context__, exc):
        if isinstance(err, OSError) and err.strerror and not isinstance(err, serial.SerialException):
            return err.strerror
    return str(exc)
