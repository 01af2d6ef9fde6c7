"""SerialSource through a real pseudo-terminal and pyserial, fed by the SimulatedDevice.

Every check compares with what the device says it sent: its counters, and its rates (regenerated
from the seed), so a frame the reader invents or mangles fails the test.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.ports import PortInfo, PortSettings, available_ports
from vgyro_gui.acquisition.protocol import AsciiFormat, format_from_name
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.ring_buffer import FrameBlock
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.errors import DataError, DeviceError

RATE_HZ = 400.0
SEED = 1234


def expected_rates(count: int, rate_hz: float = RATE_HZ) -> np.ndarray:
    """The rates the device sends for sequence numbers 0..count-1."""
    return ArraySimulator(PAPER_PRESET, rate_hz, seed=SEED).next_block(count)


class Collector:
    """An ``on_frames`` that keeps every block."""

    def __init__(self) -> None:
        self.blocks: list[FrameBlock] = []

    def __call__(self, block: FrameBlock) -> None:
        self.blocks.append(block)

    @property
    def seq(self) -> np.ndarray:
        return np.concatenate([b.seq for b in self.blocks]) if self.blocks else np.zeros(0, int)

    @property
    def rates(self) -> np.ndarray:
        return np.concatenate([b.rates for b in self.blocks])


def run_device(fmt, frames: int, **faults):
    """Stream ``frames`` sequence numbers into a started SerialSource; returns (source, device, got)."""
    device = SimulatedDevice(fmt, rate_hz=RATE_HZ, seed=SEED, frames=frames, **faults)
    got = Collector()
    source = SerialSource(device.port, PortSettings(), device.fmt, on_frames=got, rate_hz=RATE_HZ)
    source.start()  # before the device streams: the reader sees sequence number 0 first
    device.start()
    try:
        assert poll(lambda: device.finished), "the device did not finish streaming"
        assert poll(lambda: source.stats.frames == device.counters().intact)
    finally:
        source.stop()
        device.stop()
    return source, device, got


def assert_nothing_invented(got: Collector, fmt) -> None:
    """Every frame received is one the device sent, with its rates (float32 on the binary wire)."""
    seq = got.seq
    assert np.all(np.diff(seq) > 0)
    sent = expected_rates(int(seq[-1]) + 1)[seq]
    if fmt.name == "binary":
        sent = sent.astype(np.float32).astype(float)
    np.testing.assert_array_equal(got.rates, sent)


def test_a_clean_stream_arrives_whole():
    frames = 300
    source, device, got = run_device("ascii", frames)
    stats, sent = source.stats, device.counters()
    assert sent.frames_sent == frames and sent.overflowed == 0
    assert stats.frames == frames and (stats.dropped, stats.parse_errors, stats.checksum_errors) == (0, 0, 0)
    np.testing.assert_array_equal(got.seq, np.arange(frames))
    assert_nothing_invented(got, device.fmt)
    t, host_t, seq, rates = source.ring.snapshot()
    np.testing.assert_array_equal(seq, np.arange(frames))
    np.testing.assert_allclose(t, np.arange(frames) / RATE_HZ)
    assert np.all(np.diff(host_t) >= 0) and host_t[-1] - host_t[0] == pytest.approx(frames / RATE_HZ, abs=0.6)
    assert stats.state == "stopped" and stats.reconnects == 0


@pytest.mark.parametrize("name", ["ascii", "binary"])
def test_junk_between_frames_costs_no_frame(name):
    source, device, got = run_device(name, 400, garbage=0.05)
    stats, sent = source.stats, device.counters()
    assert sent.garbage_bytes > 0.02 * sent.bytes_sent
    assert stats.frames == sent.frames_sent == 400 and stats.dropped == 0
    assert stats.parse_errors > 0
    assert_nothing_invented(got, device.fmt)


@pytest.mark.parametrize("name", ["ascii", "binary"])
def test_corrupted_frames_are_counted_as_dropped_and_never_invented(name):
    frames = 600
    source, device, got = run_device(name, frames, corrupt=0.05)
    stats, sent = source.stats, device.counters()
    assert sent.corrupted > 10 and sent.overflowed == 0
    assert stats.frames == sent.intact == len(got.seq)
    # a missing frame before the first or after the last one received is no gap the reader can see
    unseen_at_ends = int(got.seq[0]) + (frames - 1 - int(got.seq[-1]))
    assert stats.dropped + unseen_at_ends == sent.corrupted
    assert stats.parse_errors + stats.checksum_errors >= sent.corrupted
    assert_nothing_invented(got, device.fmt)


def test_the_port_vanishing_and_returning_is_a_reconnection_with_its_gap(tmp_path):
    device = SimulatedDevice("ascii", rate_hz=RATE_HZ, seed=SEED)
    got = Collector()
    path = tmp_path / "rec.csv"
    recorder = Recorder(path, 3, RATE_HZ, "ascii", PortSettings(), port=device.port)

    def both(block: FrameBlock) -> None:
        got(block)
        recorder.submit(block)

    source = SerialSource(device.port, PortSettings(), device.fmt, on_frames=both, rate_hz=RATE_HZ)
    source.start()
    device.start()
    try:
        assert poll(lambda: source.stats.frames >= 100)
        device.disconnect()
        assert poll(lambda: source.state == "reconnecting")
        assert poll(lambda: device.counters().offline >= 100)  # half a second away
        device.reconnect()
        assert poll(lambda: source.stats.reconnects == 1 and source.state == "connected", timeout_s=5)
        before = source.stats.frames
        assert poll(lambda: source.stats.frames >= before + 100)
    finally:
        source.stop()
        device.stop()
        recorder.close()
    stats, sent = source.stats, device.counters()
    (gap,) = stats.gaps
    assert gap.host_t_after - gap.host_t_before >= 0.5
    assert gap.missing > 0
    assert stats.frames == len(got.seq) and stats.dropped == gap.missing
    assert_nothing_invented(got, device.fmt)  # the numbering continues across the gap
    meta = json.loads(sidecar_path(path).read_text())
    (recorded_gap,) = meta["gaps"]
    assert recorded_gap["reconnect"] and recorded_gap["missing"] == gap.missing
    assert recorded_gap["t_after"] - recorded_gap["t_before"] == pytest.approx((gap.missing + 1) / RATE_HZ)
    # what was due while away, and what the device sent into the new pty before the reader came
    # back (at most a retry interval; pyserial flushes a port's input when it opens it), is missing
    assert gap.missing >= sent.offline
    assert gap.host_t_after - gap.host_t_before == pytest.approx((gap.missing + 1) / RATE_HZ, abs=0.3)
    assert stats.frames + stats.dropped == got.seq[-1] - got.seq[0] + 1


def test_an_outage_longer_than_the_counter_wraps_keeps_the_numbering_by_host_time():
    # a 6-bit counter wraps every 64 frames (160 ms at 400 Hz): a half-second outage is several wraps,
    # and the host clock places the frames after it to +-80 ms (a loaded machine's reads lag by tens)
    fmt = AsciiFormat(seq_modulus=64)
    device = SimulatedDevice(fmt, rate_hz=RATE_HZ, seed=SEED)
    got = Collector()
    source = SerialSource(device.port, PortSettings(), fmt, on_frames=got, rate_hz=RATE_HZ)
    source.start()
    device.start()
    try:
        assert poll(lambda: source.stats.frames >= 50)
        device.disconnect()
        assert poll(lambda: device.counters().offline >= 100)
        device.reconnect()
        assert poll(lambda: source.stats.reconnects == 1)
        before = source.stats.frames
        assert poll(lambda: source.stats.frames >= before + 50)
    finally:
        source.stop()
        device.stop()
    assert_nothing_invented(got, fmt)  # the unwrapped numbers are the device's true slots
    assert source.stats.gaps[0].missing > 64


def test_a_port_that_does_not_exist_is_a_device_error_at_once(tmp_path):
    missing = str(tmp_path / "ttyNOPE")
    source = SerialSource(missing, PortSettings(), format_from_name("ascii"))
    started = time.monotonic()
    with pytest.raises(DeviceError, match="ttyNOPE: cannot open the serial port: No such file or directory"):
        source.start()
    assert time.monotonic() - started < 1.0
    assert source.state == "connecting"


def test_port_settings_are_checked_and_the_port_list_describes_ports():
    with pytest.raises(DataError, match="parity"):
        PortSettings(parity="maybe")
    with pytest.raises(DataError, match="stop bits"):
        PortSettings(stopbits=3)
    kwargs = PortSettings(baud=9600, parity="even", stopbits=2, rtscts=True).serial_kwargs()
    assert kwargs == {
        "baudrate": 9600, "bytesize": 8, "parity": "E", "stopbits": 2, "rtscts": True, "xonxoff": False
    }  # fmt: skip
    ports = available_ports()
    assert all(isinstance(p, PortInfo) and p.device and p.description for p in ports)
    usb = PortInfo("/dev/ttyACM0", "Arduino Uno", "USB VID:PID=2341:0043", 0x2341, 0x0043, None, None)
    assert usb.label == "/dev/ttyACM0 - Arduino Uno [2341:0043]"


def test_full_port_settings_open_a_real_pty():
    settings = PortSettings(baud=57600, bytesize=7, parity="odd", stopbits=2, xonxoff=True)
    with SimulatedDevice("ascii", rate_hz=RATE_HZ, seed=SEED) as device:
        source = SerialSource(device.port, settings, device.fmt, rate_hz=RATE_HZ)
        source.start()
        try:
            assert source.state == "connected"
            assert source._serial is not None and source._serial.baudrate == 57600
            assert source._serial.parity == "O" and source._serial.xonxoff
        finally:
            source.stop()


def test_a_reader_that_falls_behind_invents_no_silence():
    # the reader stalls for 1.5 s (a busy machine) while the device streams at 400 Hz: the backlog,
    # 600 frames, is more than one read takes, so the reads after the stall are back-dated from
    # their own arrival; the device was never silent, and no frame may be counted as missing
    device = SimulatedDevice("ascii", rate_hz=RATE_HZ, seed=SEED, frames=2_000)
    got = Collector()
    source = SerialSource(device.port, PortSettings(), device.fmt, on_frames=got, rate_hz=RATE_HZ)
    handle, stalled = source._handle, []

    def stalling(data: bytes, host_t: float) -> None:
        handle(data, host_t)
        if not stalled and source.stats.frames >= 400:
            stalled.append(len(data))
            time.sleep(1.5)

    source._handle = stalling
    source.start()
    device.start()
    try:
        assert poll(lambda: device.finished, timeout_s=20)
        assert poll(lambda: source.stats.frames == device.counters().intact)
    finally:
        source.stop()
        device.stop()
    assert stalled and max(len(b.seq) for b in got.blocks) < 600  # the backlog took several reads
    assert source.stats.gaps == () and source.stats.dropped == 0
    np.testing.assert_array_equal(got.seq, np.arange(2_000))
