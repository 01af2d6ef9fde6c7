"""A scripted fake device on a real pseudo-terminal: every frame's gyro1 is the index of the frame sent
(0, 1, 2 ...), so every row of a recording can be traced to the frame it came from.

A :class:`Script` lists what the device does slot by slot (a slot is one nominal frame period):
frames with the counter and clock it chooses, pauses, stalls (frames made on time but held, then sent in
one burst), line noise and junk lines that parse as frames. It also keeps what a correct recording must
hold: the index of each real frame and the time of its slot.
"""

from __future__ import annotations

import os
import threading
import time
import tty
from dataclasses import dataclass, field

from vgyro_gui.acquisition.protocol import Frame, WireFormat


@dataclass
class Script:
    """What the device sends, slot by slot, at ``rate_hz``."""

    fmt: WireFormat
    rate_hz: float
    #: (due s after the start, bytes) in order
    writes: list[tuple[float, bytes]] = field(default_factory=list)
    #: the real frames: (gyro1 = index sent, the time of its slot in s after the first frame's)
    expected: list[tuple[int, float]] = field(default_factory=list)
    slot: int = 0
    seq: int = 0
    _held: list[bytes] | None = None

    def _send(self, data: bytes, due_slot: float) -> None:
        if self._held is not None:
            self._held.append(data)
        else:
            self.writes.append((due_slot / self.rate_hz, data))

    def frames(
        self, count: int, seq: int | None = None, device_t=None, rates=None, counter_step: int = 1
    ) -> Script:
        """``count`` frames in the next slots; the counter from ``seq`` (default: where it is), device
        time ``device_t(slot)`` (s) when given, rates ``rates(index)`` (default ``(index, seq, 0)``)."""
        if seq is not None:
            self.seq = seq
        for _ in range(count):
            index = len(self.expected)
            values = (float(index), float(self.seq), 0.0) if rates is None else rates(index)
            t = None if device_t is None else device_t(self.slot)
            self._send(self.fmt.encode(Frame(self.seq, values, t)), self.slot)
            self.expected.append((index, self.slot / self.rate_hz))
            self.seq = (self.seq + counter_step) % self.fmt.seq_modulus
            self.slot += 1
        return self

    def pause(self, seconds: float, counting: bool = False) -> Script:
        """No frame for ``seconds``; the counter goes on counting the slots when ``counting``."""
        slots = round(seconds * self.rate_hz)
        self.slot += slots
        if counting:
            self.seq = (self.seq + slots) % self.fmt.seq_modulus
        return self

    def noise(self, seconds: float, line: bytes = b"#### line noise ####\n") -> Script:
        """Line noise instead of frames for ``seconds`` (a line per slot that never parses)."""
        for _ in range(round(seconds * self.rate_hz)):
            self._send(line, self.slot)
            self.slot += 1
        return self

    def junk_frame(self, seq: int) -> Script:
        """A line that parses as a frame but is not one (gyro1 = -1), between two slots."""
        self._send(self.fmt.encode(Frame(seq, (-1.0, -1.0, -1.0))), self.slot - 0.5)
        return self

    def stall(self) -> Script:
        """From here, frames are made on time but held (see :meth:`burst`)."""
        self._held = []
        return self

    def burst(self) -> Script:
        """Send the held frames at once, at the current slot."""
        held, self._held = self._held or [], None
        self.writes.append((self.slot / self.rate_hz, b"".join(held)))
        return self


class ScriptedDevice:
    """A pty whose master side writes a :class:`Script` on time, from a thread."""

    def __init__(self, script: Script) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self.script = script
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        start = time.monotonic()
        for due, data in self.script.writes:
            if self._stop.wait(max(0.0, start + due - time.monotonic())):
                return
            view = memoryview(data)
            while view:
                view = view[os.write(self.master, view) :]

    @property
    def finished(self) -> bool:
        return not self._thread.is_alive()

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        os.close(self.master)
        os.close(self._slave)
