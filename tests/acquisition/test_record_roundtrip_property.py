"""Property: a random valid device (format, rate) with random faults (counter glitches, jumps for good,
restarts, junk lines that parse, lost frames, stalls with their burst, silences, rates that are no
gyro's, the port vanishing and coming back mid-line), read through the reader's own byte path
(``SerialSource._handle``, the parser and the time base, with host read times that lag by a random
latency), recorded, then loaded: every real frame is there once, in order (gyro1 = the index of the
frame sent), at the time of its slot, with the rates sent (missing where they were no gyro's), and
nothing else."""

from __future__ import annotations

import random

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.acquisition.port_drain import READ_TIMEOUT_S
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, Frame
from vgyro_gui.acquisition.recorder import Recorder
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.time_base import LATENCY_TOLERANCE_S
from vgyro_gui.io.loader import load_recording

#: the examples each run makes (the report quotes this number)
EXAMPLES = 40

FAULTS = st.one_of(
    st.tuples(st.just("frames"), st.integers(1, 400)),
    st.tuples(st.just("glitch"), st.integers(0, 2**20)),
    st.tuples(st.just("jump"), st.integers(0, 2**20)),
    st.tuples(st.just("junk"), st.integers(0, 2**20)),
    st.tuples(st.just("lost"), st.integers(1, 1500)),
    st.tuples(st.just("stall"), st.floats(0.1, 2.5)),
    st.tuples(st.just("silence"), st.floats(1.5, 3.0)),
    st.tuples(st.just("bad"), st.sampled_from(["nan", "inf", "huge", "all"])),
    st.tuples(st.just("outage"), st.integers(1, 600)),
)


class Device:
    """Makes the frames of a script with their send times; the real ones are kept as expected."""

    def __init__(self, fmt, rate_hz: float, rng: random.Random) -> None:
        self.fmt, self.rate_hz, self.rng = fmt, rate_hz, rng
        self.modulus = fmt.seq_modulus
        self.seq = rng.randrange(self.modulus)
        self.slot = 0
        self.sends: list[tuple[float, bytes]] = []  # (send time s, bytes)
        self.expected: list[tuple[int, float, tuple]] = []  # index, slot time, rates as recorded
        self.silences = 0
        self._held_until: float | None = None

    def _far(self, salt: int) -> int:
        """A counter value that host time can tell is wrong (over a second of slots away)."""
        span = self.modulus - 4 * int(self.rate_hz)
        return (self.seq + 2 * int(self.rate_hz) + salt % span) % self.modulus

    def frame(self, rates=None, seq: int | None = None) -> None:
        index = len(self.expected)
        sent = (float(index), 0.5, -0.25) if rates is None else rates
        if isinstance(self.fmt, BinaryFormat):
            sent = tuple(float(np.float32(v)) for v in sent)  # float32 on the wire
        recorded = tuple(v if abs(v) <= 1e6 else np.nan for v in sent)  # nan compares False: kept nan
        when = self.slot / self.rate_hz
        self.sends.append((when if self._held_until is None else self._held_until, self._encode(seq, sent)))
        if not all(np.isnan(recorded)):
            self.expected.append((index, when, recorded))
        else:
            self.expected.append((index, when, None))  # sent, never recorded: counted as invalid
        self.seq = (self.seq + 1) % self.modulus
        self.slot += 1

    def _encode(self, seq: int | None, rates) -> bytes:
        return self.fmt.encode(Frame(self.seq if seq is None else seq, rates))

    def apply(self, fault) -> None:
        kind, arg = fault
        if kind == "frames":
            for _ in range(arg):
                self.frame()
        elif kind == "glitch":
            self.frame(seq=self._far(arg))
        elif kind == "jump":
            self.seq = self._far(arg)
            self.frame()
        elif kind == "junk":
            when = (self.slot - 0.5) / self.rate_hz
            self.sends.append((when, self.fmt.encode(Frame(self._far(arg), (-1.0, -1.0, -1.0)))))
        elif kind == "lost":
            self.seq = (self.seq + arg) % self.modulus
            self.slot += arg
        elif kind == "stall":
            self._held_until = (self.slot + round(arg * self.rate_hz)) / self.rate_hz
            for _ in range(round(arg * self.rate_hz)):
                self.frame()
            self._held_until = None
        elif kind == "outage":  # the port vanishes; the device counts on; the first bytes back are a cut line
            self.sends.append((self.slot / self.rate_hz, None))
            self.seq = (self.seq + arg) % self.modulus
            self.slot += arg
            line = self.fmt.encode(Frame(self.seq, (float(len(self.expected)), 0.5, -0.25)))
            self.sends.append((self.slot / self.rate_hz, line[1 + arg % (len(line) - 2) :]))
        elif kind == "silence":
            self.slot += round(arg * self.rate_hz)
            self.silences += 1
        else:
            index = float(len(self.expected))
            bad = {
                "nan": (np.nan, 0.5, -0.25), "inf": (index, np.inf, -np.inf), "huge": (3.4e38, 0.5, 2e6),
                "all": (np.nan, np.inf, 3.4e38),
            }[arg]  # fmt: skip
            if isinstance(self.fmt, AsciiFormat):  # a line with nan or inf does not parse: 2e6 does
                bad = tuple(v if np.isfinite(v) and abs(v) < 1e6 else 2e6 for v in bad)
            self.frame(rates=bad)


def reads(device: Device, rng: random.Random) -> list[tuple[float, bytes]]:
    """What the reader's reads return: bytes that arrived by each read time (latency 1..20 ms); None
    where the port vanished."""
    arrivals, last = [], 0.0
    for when, data in device.sends:  # a serial link keeps the order of the bytes
        last = max(last, when + rng.uniform(0.001, 0.02))
        arrivals.append((last, data))
    out, now, pending = [], 0.0, b""
    for arrival, data in arrivals:
        if data is None:  # the port vanished: what was read is read, then the reader finds it gone
            if pending:
                out.append((now, pending))
                pending = b""
            out.append((max(now, arrival), None))
            continue
        while now + READ_TIMEOUT_S < arrival:  # quiet reads return empty after their timeout
            if pending:
                out.append((now, pending))
                pending = b""
            now += READ_TIMEOUT_S
            out.append((now, b""))
        now = max(now, arrival)
        pending += data
        if len(pending) > 2048 or rng.random() < 0.3:
            out.append((now, pending))
            pending = b""
    if pending:
        out.append((now, pending))
    return out


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    binary=st.booleans(),
    rate_hz=st.sampled_from([100.0, 250.0, 500.0]),
    faults=st.lists(FAULTS, max_size=6),
    seed=st.integers(0, 2**32 - 1),
)
def test_recorded_then_loaded_is_what_the_device_sent(tmp_path_factory, binary, rate_hz, faults, seed):
    rng = random.Random(seed)
    fmt = BinaryFormat() if binary else AsciiFormat()
    device = Device(fmt, rate_hz, rng)
    device.apply(("frames", 50))
    for fault in faults:
        device.apply(fault)
        device.apply(("frames", 50))  # each fault between stretches of frames
    path = tmp_path_factory.mktemp("prop") / "rec.csv"
    recorder = Recorder(path, 3, rate_hz, fmt.name, PortSettings())
    source = SerialSource("/nonexistent", PortSettings(), fmt, on_frames=recorder.submit, rate_hz=rate_hz)
    for host_t, data in reads(device, rng):
        if data is None:
            source._lost()
        elif data:
            source._handle(data, host_t)
        else:
            source._deliver(source._time.release(host_t))
    source._deliver(source._time.release(1e9, final=True))
    recorder.close()
    recording = load_recording(path)
    kept = [(k, t, rates) for k, t, rates in device.expected if rates is not None]
    assert recording.samples == len(kept)
    np.testing.assert_array_equal(recording.gyros, np.array([rates for _, _, rates in kept]))
    t = np.array([t for _, t, _ in kept])
    error = np.abs((recording.t - recording.t[0]) - (t - t[0]))
    tolerance = LATENCY_TOLERANCE_S if device.silences else 1e-6
    assert error.max() <= tolerance, (error.max(), int(error.argmax()))
