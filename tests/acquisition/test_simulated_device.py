"""The simulated device, read for real through its pseudo-terminal with pyserial."""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np
import pytest
import serial

from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, Frame, make_parser
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.errors import DataError, DeviceError


def poll(condition: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.01)


def read_until_finished(dev: SimulatedDevice, port: serial.Serial, parser, timeout: float) -> list[Frame]:
    """Frames read until the device has written all its frames and the pty is drained."""
    frames: list[Frame] = []
    deadline = time.monotonic() + timeout
    while not dev.finished:
        assert time.monotonic() < deadline, "the device did not finish in time"
        frames += parser.feed(port.read(4096))
    while chunk := port.read(4096):  # the rest of the kernel buffer (read times out when empty)
        frames += parser.feed(chunk)
    return frames


def test_frames_arrive_at_the_rate_in_sequence():
    with SimulatedDevice("ascii", rate_hz=100.0, seed=1, frames=400) as dev:
        with serial.Serial(dev.port, timeout=0.05) as port:
            parser = make_parser(dev.fmt)
            arrivals: list[tuple[float, int]] = []
            settled = None  # frames due while the device started (its first noise block, the open)
            while len(arrivals) < 100:  # come in one burst: left out, up to 0.3 s after the first frame
                for frame in parser.feed(port.read(256)):
                    now = time.monotonic()
                    settled = settled or now + 0.3
                    if now >= settled:
                        arrivals.append((now, frame.seq))
    seqs = [s for _, s in arrivals]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
    elapsed = arrivals[-1][0] - arrivals[0][0]
    expected = (len(seqs) - 1) / 100.0
    assert 0.7 * expected < elapsed < expected + 0.5, elapsed  # reads of ~4 frames, one stamp each
    assert parser.stats.parse_errors == parser.stats.dropped == 0


@pytest.mark.parametrize(
    "fmt", [AsciiFormat(), AsciiFormat(checksum=True, device_time=True), BinaryFormat()], ids=repr
)
def test_accounting_of_junk_corruption_and_drops_is_exact(fmt):
    count, rate = 600, 600.0
    dev = SimulatedDevice(fmt, rate_hz=rate, garbage=0.05, corrupt=0.05, drop=0.05, seed=7, frames=count)
    try:
        with serial.Serial(dev.port, timeout=0.05) as port:
            dev.start()
            parser = make_parser(fmt)
            frames = read_until_finished(dev, port, parser, timeout=30)
    finally:
        dev.stop()
    c = dev.counters()
    assert c.sequence_numbers == count and c.overflowed == c.offline == 0
    assert c.corrupted > 0 and c.dropped > 0 and c.garbage_bytes > 0
    assert 0.02 < c.garbage_bytes / c.bytes_sent < 0.10
    stats = parser.stats
    # every intact frame arrives; every corrupted or left-out one is a gap in the sequence
    assert stats.frames == len(frames) == c.intact
    unseen_at_the_ends = frames[0].seq + (count - 1 - frames[-1].seq)  # no gap to see them by
    assert stats.dropped == c.dropped + c.corrupted - unseen_at_the_ends
    if fmt.name == "binary" or fmt.checksum:
        assert stats.checksum_errors == c.corrupted
    # nothing invented: each frame holds exactly the simulated rates of its sequence number
    truth = ArraySimulator(PAPER_PRESET, rate, seed=7).next_block(count)
    got = np.array([f.rates for f in frames])
    want = truth[[f.seq for f in frames]]
    if fmt.name == "binary":
        want = want.astype(np.float32).astype(float)
    np.testing.assert_array_equal(got, want)
    if fmt.name == "ascii" and fmt.device_time:
        np.testing.assert_allclose([f.device_t for f in frames], [f.seq / rate for f in frames])


def test_disconnect_and_reconnect_on_the_same_path():
    with SimulatedDevice("binary", rate_hz=200.0, seed=3) as dev:
        parser = make_parser(dev.fmt)
        with serial.Serial(dev.port, timeout=0.05) as port:
            frames: list[Frame] = []
            poll(lambda: bool(frames.extend(parser.feed(port.read(256))) or len(frames) > 20), 10, "frames")
            dev.disconnect()
            assert not dev.connected and not os.path.exists(dev.port)
            with pytest.raises(serial.SerialException):
                deadline = time.monotonic() + 5
                while time.monotonic() < deadline:
                    parser.feed(port.read(256))
        with pytest.raises(serial.SerialException):
            serial.Serial(dev.port)
        last_before = frames[-1].seq
        poll(lambda: dev.counters().offline > 10, 10, "frames to fall while offline")
        dev.reconnect()
        with serial.Serial(dev.port, timeout=0.05) as port:
            after: list[Frame] = []
            poll(lambda: bool(after.extend(parser.feed(port.read(256))) or len(after) > 20), 10, "frames")
        with pytest.raises(DeviceError, match="already connected"):
            dev.reconnect()
    c = dev.counters()
    assert c.reconnects == 1 and c.offline > 10
    assert after[0].seq > last_before + c.offline - 1  # the device kept counting while away
    assert parser.stats.restarts == 0 and parser.stats.dropped >= c.offline
    assert not os.path.exists(dev.port)


def test_never_blocks_when_nobody_reads():
    count = 3000  # 200 kB of ASCII: far more than the pty's buffer and the queue hold
    dev = SimulatedDevice("ascii", rate_hz=5000.0, seed=0, queue_limit=2048, frames=count).start()
    try:
        poll(lambda: dev.counters().sequence_numbers == count, 20, "every frame to fall due")
    finally:
        started = time.monotonic()
        dev.stop()
    assert time.monotonic() - started < 2.0
    c = dev.counters()
    assert c.frames_sent > 0 and c.overflowed > 1000 and c.sequence_numbers == count
    assert not os.path.exists(os.path.dirname(dev.port))


def test_rejects_bad_options():
    with pytest.raises(DataError, match="garbage"):
        SimulatedDevice(garbage=1.0)
    with pytest.raises(DataError, match="rate"):
        SimulatedDevice(rate_hz=0)
    with pytest.raises(DataError, match="4 gyros"):
        SimulatedDevice(BinaryFormat(n_gyros=4), noises=PAPER_PRESET)
