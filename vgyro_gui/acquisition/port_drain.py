"""The port drained by a process of its own: raw bytes into a shared-memory ring (issue 32, item 5).

Why: the reader thread parses, places and records every frame in the window's process, and needs
the GIL for it. On a loaded machine (load 6-10 on 2 cores) that process got too little CPU, the reader
waited longer than the kernel holds a late reader's bytes (a tty's 4 KiB line buffer: ~40 ms of a
1 kHz 24-gyro board's 106 KB/s), and an hour lost 262,235 frames. A :class:`PortDrain` opens the port
in a child process (multiprocessing's ``spawn``: never a fork of a Qt process) that does nothing but
read what has arrived every :data:`DRAIN_INTERVAL_S` and copy it, with its arrival time, into a
:class:`ByteRing` in shared memory of :data:`RING_BYTES` (5 min of that board). The reader thread
(:class:`~vgyro_gui.acquisition.serial_source.SerialSource` with ``drain=True``) takes the bytes from
there and parses them as before: parsers, checksums, time base and recorder are unchanged, and a late
reader costs nothing until the ring is full. The child needs about 1 % of a core and no GIL of the
window's, so the kernel's buffer stays drained whatever the window does.

Losses are never silent. The ring never overwrites what the reader has not taken: when it is full the
child throws the new bytes away and counts them (:attr:`ByteRing.lost_bytes`), and marks the next
bytes it stores (:data:`BYTES_AFTER_LOSS`), so the reader starts a fresh parser there (no frame is
spliced from both sides of the hole) and the frames lost show as dropped by the sequence counter. A
child that dies is seen by the reader (:attr:`PortDrain.alive`), which reports it and starts another.

Records in the ring: a 16-byte header (float64 ``time.monotonic()``, the same clock in every process
of the machine; uint32 payload length; uint32 kind) and the payload, wrapping around the ring's end.
One writer (the child) stores a record's bytes, then publishes its new total; one reader copies up to
that total, then publishes its own; each total is one aligned 8-byte store, and x86-64 keeps stores in
program order (a weakly ordered CPU would need a barrier between the two: not tried here). Control: a
pipe for the child's hello (the port opened, or why not), writes to the device and stop; the child
also stops when the pipe breaks (the window's process died), so it never holds a port alone.

This module imports only the standard library, pyserial and :mod:`vgyro_gui.errors`: all a child imports.
``spawn`` runs a new interpreter that imports the main module again (as ``__mp_main__``): a script
that opens a port through :class:`~vgyro_gui.acquisition.live_session.LiveSession` must keep its work
under ``if __name__ == "__main__":``, as vgyro's own entry points do, and a frozen build must call
``multiprocessing.freeze_support()`` first. Starting the child takes 0.2 s on a quiet machine, up to
2 s on a loaded one (the caller of :meth:`PortDrain.start` waits that long).
"""

from __future__ import annotations

import errno
import itertools
import multiprocessing
import os
import struct
import threading
import time
from multiprocessing import shared_memory
from typing import Any, NamedTuple

import serial

from vgyro_gui.errors import DeviceError

#: the shared ring's size, bytes: 5.3 min of a 1 kHz MIMU4444 board (106-byte frames, 106 KB/s), 2.4 h
#: of three ASCII gyros at 100 Hz; only the part written is ever touched (resident)
RING_BYTES = 32 * 2**20
#: the child reads what has arrived this often, s: half of the reader thread's 10 ms, ~530 bytes a read
#: of that board, an eighth of the tty's 4 KiB; some 200 wake-ups a second, ~1 % of a core
DRAIN_INTERVAL_S = 0.005
#: a read that brings at least this many bytes is catching up (the tty's 4 KiB line buffer was
#: filling): the next read follows at once, not after the interval (which would cap the drain at 4 KiB
#: per interval); the child's reads and the in-process reader thread's (``SerialSource(drain=False)``)
CATCH_UP_BYTES = 2048
#: how long a read waits for bytes, s (also how soon the child notices stop)
READ_TIMEOUT_S = 0.05
#: how long the child may take to start and open the port, s (a spawn on a loaded 2-core machine)
START_TIMEOUT_S = 60.0
#: how long a write to the device may take to be confirmed, s
WRITE_TIMEOUT_S = 5.0

#: record kinds
BYTES, BYTES_AFTER_LOSS, PORT_LOST, PORT_OPENED = range(4)
_RECORD = struct.Struct("<dII")
#: the ring's header: int64 totals written, read, lost bytes (64 bytes, a cache line)
_HEADER_BYTES = 64
_WRITTEN, _READ, _LOST = range(3)
_names = itertools.count()


class Record(NamedTuple):
    """One record of the ring: ``kind`` (:data:`BYTES`...), arrival ``host_t`` (s, monotonic), bytes."""

    kind: int
    host_t: float
    data: bytes


class ByteRing:
    """Records in a shared buffer: one writer process, one reader; see the module's notes.

    Parameters
    ----------
    buffer : memoryview
        A shared memory block's buffer, at least ``capacity`` + 64 bytes.
    capacity : int
        Bytes of records the ring holds.
    """

    def __init__(self, buffer: memoryview, capacity: int) -> None:
        self.capacity = int(capacity)
        self._totals = buffer[:_HEADER_BYTES].cast("q")
        self._data = buffer[_HEADER_BYTES : _HEADER_BYTES + self.capacity]

    @staticmethod
    def size(capacity: int) -> int:
        """The shared block's size for a ring of ``capacity`` bytes."""
        return _HEADER_BYTES + int(capacity)

    @property
    def lost_bytes(self) -> int:
        """Bytes thrown away because the ring was full."""
        return int(self._totals[_LOST])

    def put(self, kind: int, host_t: float, data: bytes = b"") -> bool:
        """Writer: store a record; False (nothing stored) when it does not fit."""
        written = self._totals[_WRITTEN]
        size = _RECORD.size + len(data)
        if size > self.capacity - (written - self._totals[_READ]):
            return False
        self._copy_in(written, _RECORD.pack(host_t, len(data), kind))
        self._copy_in(written + _RECORD.size, data)
        self._totals[_WRITTEN] = written + size
        return True

    def lose(self, count: int) -> None:
        """Writer: count ``count`` bytes that found no room."""
        self._totals[_LOST] += count

    def take(self) -> list[Record]:
        """Reader: every record stored since the last call, oldest first."""
        start, end = self._totals[_READ], self._totals[_WRITTEN]
        records, at = [], start
        while at < end:
            host_t, length, kind = _RECORD.unpack(self._copy_out(at, _RECORD.size))
            records.append(Record(kind, host_t, self._copy_out(at + _RECORD.size, length)))
            at += _RECORD.size + length
        self._totals[_READ] = end
        return records

    def release(self) -> None:
        """Let go of the views on the shared buffer (before the block is closed)."""
        self._totals.release()
        self._data.release()

    def _copy_in(self, total: int, data: bytes) -> None:
        at = total % self.capacity
        first = min(len(data), self.capacity - at)
        self._data[at : at + first] = data[:first]
        self._data[: len(data) - first] = data[first:]

    def _copy_out(self, total: int, count: int) -> bytes:
        at = total % self.capacity
        first = min(count, self.capacity - at)
        return bytes(self._data[at : at + first]) + bytes(self._data[: count - first])


class PortDrain:
    """A child process that reads ``port`` into a :class:`ByteRing`; :meth:`take` gives its records.

    Parameters
    ----------
    port : str
        The device path.
    serial_kwargs : dict
        ``serial.Serial``'s settings (:meth:`PortSettings.serial_kwargs`, without port and timeout).
    flush : bool
        Throw away what is waiting on the port once it is open (``drop_backlog``), counted.
    capacity : int
        The ring's bytes (:data:`RING_BYTES`; tests make it small to see the loss counted).
    retry_interval_s : float
        How often the child tries to open a port that vanished again, s.
    """

    def __init__(
        self,
        port: str,
        serial_kwargs: dict[str, Any],
        *,
        flush: bool = False,
        capacity: int = RING_BYTES,
        retry_interval_s: float = 1.0,
    ) -> None:
        self.port = port
        self._kwargs = dict(serial_kwargs)
        self._flush = bool(flush)
        self.capacity = int(capacity)
        self._retry_interval_s = float(retry_interval_s)
        self.name = f"vgyro-drain-{os.getpid()}-{next(_names)}"
        self._memory: shared_memory.SharedMemory | None = None
        self._ring: ByteRing | None = None
        self._process: Any = None
        self._conn: Any = None
        self._lock = threading.Lock()  # one request on the pipe at a time
        self._lost_at_stop = 0

    def start(self) -> tuple[float, int]:
        """Start the child and wait until it opened the port: (when it opened, s monotonic; the bytes
        flushed). Raises :class:`DeviceError` when it cannot open the port, OSError when the shared
        memory cannot be made (a file size limit below the ring's, no /dev/shm): nothing is left behind.
        """
        context = multiprocessing.get_context("spawn")
        _check_file_size_limit(ByteRing.size(self.capacity))
        self._memory = shared_memory.SharedMemory(self.name, create=True, size=ByteRing.size(self.capacity))
        self._ring = ByteRing(self._memory.buf, self.capacity)
        self._conn, child_end = context.Pipe()
        self._process = context.Process(
            target=drain_port,
            args=(
                self.name, self.capacity, self.port, self._kwargs, self._flush, self._retry_interval_s,
                child_end,
            ),
            name=f"vgyro port drain {self.port}",
            daemon=True,
        )  # fmt: skip
        try:
            self._process.start()
            child_end.close()
            hello = self._conn.recv() if self._conn.poll(START_TIMEOUT_S) else ("error", "it did not start")
        except (OSError, EOFError):
            hello = ("error", "the process to read it ended at its start")
        except BaseException:
            self.stop()
            raise
        if hello[0] != "opened":
            self.stop()
            raise DeviceError(f"{self.port}: cannot open the serial port: {hello[1]}")
        return float(hello[1]), int(hello[2])

    @property
    def alive(self) -> bool:
        """True while the child runs."""
        return self._process is not None and self._process.is_alive()

    @property
    def pid(self) -> int | None:
        """The child's process id (None before it started)."""
        return None if self._process is None else self._process.pid

    @property
    def exitcode(self) -> int | None:
        """The child's exit status (negative: the signal that ended it), None while it runs."""
        return None if self._process is None else self._process.exitcode

    @property
    def lost_bytes(self) -> int:
        """Bytes the ring had no room for."""
        return self._lost_at_stop if self._ring is None else self._ring.lost_bytes

    def take(self) -> list[Record]:
        """The records stored since the last call (the reader thread's)."""
        return [] if self._ring is None else self._ring.take()

    def send(self, data: bytes) -> None:
        """Write ``data`` to the device through the child; :class:`DeviceError` when it cannot."""
        with self._lock:
            try:
                self._conn.send(("write", bytes(data)))
                reply = self._conn.recv() if self._conn.poll(WRITE_TIMEOUT_S) else ("error", "no answer")
            except (OSError, EOFError, AttributeError):
                reply = ("error", "its reader process has stopped")
        if reply[0] != "ok":
            raise DeviceError(f"{self.port}: cannot write to the device: {reply[1]}")

    def stop(self) -> list[Record]:
        """Stop the child (joined), and unlink the shared memory; the records it left behind."""
        with self._lock:
            process, conn, self._process, self._conn = self._process, self._conn, None, None
            if process is not None:
                try:
                    conn.send(("stop",))
                except OSError:
                    pass  # the child has gone already: its end of the pipe is closed
                process.join(2.0)
                if process.is_alive():
                    process.kill()
                    process.join(2.0)
            if conn is not None:
                conn.close()
        left = self.take()
        if self._ring is not None:
            self._lost_at_stop = self._ring.lost_bytes
            self._ring.release()
            self._ring = None
        if self._memory is not None:
            self._memory.close()
            self._memory.unlink()
            self._memory = None
        return left


def _check_file_size_limit(size: int) -> None:
    """OSError when the process may not make a file of ``size`` bytes (``ulimit -f``): shared memory is
    one, and a failed one confuses multiprocessing's resource tracker (it prints a KeyError)."""
    try:
        import resource
    except ImportError:  # Windows: no such limit
        return
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    if soft != resource.RLIM_INFINITY and soft < size:
        raise OSError(errno.EFBIG, f"the file size limit ({soft:,} B) is below the shared ring's {size:,} B")


def open_port(port: str, serial_kwargs: dict[str, Any]) -> serial.Serial:
    """``port`` opened for reading (exclusive, :data:`READ_TIMEOUT_S`); pyserial's errors as they come."""
    return serial.Serial(port, timeout=READ_TIMEOUT_S, exclusive=True, **serial_kwargs)


def close_port(port: serial.Serial) -> None:
    """Close ``port``, whatever state its device is in."""
    try:
        port.close()
    except (serial.SerialException, OSError):
        pass  # the device is already gone: nothing left to release


#: most reads :func:`flush_input` makes: what a port holds at its opening, never a stream chased for long
FLUSH_READS = 64


def flush_input(port: serial.Serial) -> int:
    """Throw away the bytes waiting on ``port``; how many there were.

    They are read, not flushed by the driver (``reset_input_buffer``): a pty's kernel holds up to
    ~64 KiB in its flip buffers beyond the 4 KiB ``in_waiting`` shows, and a flush threw those away
    uncounted (a device's queued second went missing from the backlog's count about one connect in
    five on a busy machine). At most :data:`FLUSH_READS` reads of what is waiting, each at once."""
    flushed = 0
    try:
        for _ in range(FLUSH_READS):
            waiting = int(port.in_waiting)
            if not waiting:
                break
            flushed += len(port.read(waiting))
    except (serial.SerialException, OSError, AttributeError):
        pass  # a port (or URL handler) that cannot tell: its first reads carry the backlog
    return flushed


def reason(exc: BaseException) -> str:
    """The OS's words for why a port would not open (pyserial wraps them in its own message)."""
    for err in (exc.__context__, exc):
        if isinstance(err, OSError) and err.strerror and not isinstance(err, serial.SerialException):
            return err.strerror
    return str(exc)


# -- the child ------------------------------------------------------------------------------------------


def drain_port(
    name: str,
    capacity: int,
    port: str,
    serial_kwargs: dict[str, Any],
    flush: bool,
    retry_interval_s: float,
    conn: Any,
) -> None:
    """The child's whole life: open ``port``, say so on ``conn``, copy its bytes into the ring."""
    memory = shared_memory.SharedMemory(name)
    ring = ByteRing(memory.buf, capacity)
    try:
        try:
            link: serial.Serial | None = open_port(port, serial_kwargs)
        except (serial.SerialException, OSError, ValueError) as exc:
            conn.send(("error", reason(exc)))
            return
        flushed = flush_input(link) if flush else 0
        conn.send(("opened", time.monotonic(), flushed))
        _Drainer(ring, port, serial_kwargs, retry_interval_s, link).run(conn)
    finally:
        ring.release()
        memory.close()


class _Drainer:
    """The child's loop: read, store, answer the pipe; reopen a port that vanished."""

    def __init__(
        self, ring: ByteRing, port: str, kwargs: dict[str, Any], retry_s: float, link: serial.Serial
    ) -> None:
        self.ring, self.port, self.kwargs, self.retry_s = ring, port, kwargs, retry_s
        self.link: serial.Serial | None = link
        self.after_loss = False
        self.controls: list[tuple[int, float]] = []  # port lost / opened, kept until the ring has room
        self.next_open = 0.0

    def run(self, conn: Any) -> None:
        while True:
            try:
                if conn.poll() and not self.answer(conn, conn.recv()):
                    return
            except (EOFError, OSError):
                return  # the window's process is gone: so is the reason to hold the port
            while self.controls and self.ring.put(*self.controls[0]):
                self.controls.pop(0)
            if self.link is None:
                self.reopen()
                continue
            try:
                data = self.link.read(max(1, self.link.in_waiting))
            except (serial.SerialException, OSError):
                self.lost()
                continue
            if data:
                self.store(time.monotonic(), data)
            elif self.port.startswith("/") and not os.path.exists(self.port):
                self.lost()
            if len(data) < CATCH_UP_BYTES:
                time.sleep(DRAIN_INTERVAL_S)

    def answer(self, conn: Any, message: tuple) -> bool:
        """Carry out a request; False for stop."""
        if message[0] == "stop":
            return False
        if self.link is None:
            conn.send(("error", "not connected: nothing was sent"))
            return True
        try:
            self.link.write(message[1])
        except (serial.SerialException, OSError) as exc:
            conn.send(("error", reason(exc)))
        else:
            conn.send(("ok",))
        return True

    def store(self, host_t: float, data: bytes) -> None:
        kind = BYTES_AFTER_LOSS if self.after_loss else BYTES
        if not self.controls and self.ring.put(kind, host_t, data):
            self.after_loss = False
        else:
            self.ring.lose(len(data))
            self.after_loss = True

    def lost(self) -> None:
        if self.link is not None:
            close_port(self.link)
        self.link = None
        self.controls.append((PORT_LOST, time.monotonic()))
        self.next_open = 0.0

    def reopen(self) -> None:
        now = time.monotonic()
        if now >= self.next_open:
            try:
                self.link = open_port(self.port, self.kwargs)
            except (serial.SerialException, OSError, ValueError):
                self.next_open = now + self.retry_s
            else:
                self.controls.append((PORT_OPENED, time.monotonic()))
                return
        time.sleep(min(self.retry_s, READ_TIMEOUT_S))
