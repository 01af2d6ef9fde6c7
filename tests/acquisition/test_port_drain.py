"""The port drained by a process of its own (``acquisition.port_drain``): the shared ring, the child on
a real pseudo-terminal (``os.openpty``), its errors, its death, its stop, and a full ring's loss.

Every check compares with what the device sent (the simulated array's rates regenerated from its
seed), so a frame spliced across a hole, or lost without a count, fails the test.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.port_drain import (
    BYTES,
    BYTES_AFTER_LOSS,
    PORT_LOST,
    ByteRing,
    PortDrain,
    Record,
)
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.ring_buffer import FrameBlock
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.errors import DeviceError

SHM = Path("/dev/shm")
SEED = 77


def ours_in_shm() -> list[str]:
    """This process's drains' shared memory blocks still named in /dev/shm."""
    prefix = f"vgyro-drain-{os.getpid()}-"
    return sorted(name for name in os.listdir(SHM) if name.startswith(prefix)) if SHM.is_dir() else []


def test_records_come_back_whole_and_in_order_across_the_rings_end():
    capacity = 100
    ring = ByteRing(memoryview(bytearray(ByteRing.size(capacity))), capacity)
    sent = []
    for i in range(40):  # 16-byte headers and 0-20 byte payloads: the ring wraps many times
        record = Record(BYTES, float(i), bytes([i]) * (i % 21))
        assert ring.put(*record)
        sent.append(record)
        if i % 2 == 1:
            assert ring.take() == sent
            sent = []
    assert ring.take() == sent
    assert ring.take() == []
    ring.release()


def test_a_full_ring_stores_nothing_more_until_read():
    capacity = 64
    ring = ByteRing(memoryview(bytearray(ByteRing.size(capacity))), capacity)
    assert ring.put(BYTES, 1.0, b"x" * 30)  # 46 of 64 bytes
    assert not ring.put(BYTES, 2.0, b"y" * 3)  # 19 more do not fit: nothing stored
    ring.lose(3)
    assert ring.lost_bytes == 3
    assert ring.take() == [Record(BYTES, 1.0, b"x" * 30)]
    assert ring.put(BYTES_AFTER_LOSS, 3.0, b"z" * 48)  # exactly full
    assert ring.take() == [Record(BYTES_AFTER_LOSS, 3.0, b"z" * 48)]
    ring.release()


def test_the_child_reads_the_port_writes_to_it_and_leaves_nothing_behind():
    master, slave = os.openpty()
    try:
        drain = PortDrain(os.ttyname(slave), PortSettings().serial_kwargs())
        opened_t, flushed = drain.start()
        assert flushed == 0 and abs(time.monotonic() - opened_t) < 60
        assert drain.name in ours_in_shm()
        os.write(master, b"1,2,3\n" * 50)
        got: list[Record] = []
        assert poll(lambda: got.extend(drain.take()) or sum(len(r.data) for r in got) == 300)
        assert {r.kind for r in got} == {BYTES} and all(opened_t <= r.host_t <= time.monotonic() for r in got)
        assert b"".join(r.data for r in got) == b"1,2,3\n" * 50
        drain.send(b"start\r\n")
        assert os.read(master, 64) == b"start\r\n"
        assert drain.alive
        process = drain._process
        drain.stop()
        assert not process.is_alive() and process.exitcode == 0  # joined, ended by itself
        assert ours_in_shm() == []  # unlinked
        with pytest.raises(DeviceError, match="cannot write"):
            drain.send(b"x")
    finally:
        os.close(master)
        os.close(slave)


def test_a_port_that_will_not_open_is_one_line_and_leaves_no_process_nor_memory(tmp_path):
    drain = PortDrain(str(tmp_path / "ttyNONE"), PortSettings().serial_kwargs())
    with pytest.raises(DeviceError) as error:
        drain.start()
    assert (
        str(error.value) == f"{tmp_path / 'ttyNONE'}: cannot open the serial port: No such file or directory"
    )
    assert not drain.alive and ours_in_shm() == []


def test_a_vanished_port_is_a_loss_record():
    master, slave = os.openpty()
    link = Path(os.environ.get("TMPDIR", "/tmp")) / f"vgyro-test-tty-{os.getpid()}"
    link.unlink(missing_ok=True)
    link.symlink_to(os.ttyname(slave))
    drain = PortDrain(str(link), PortSettings().serial_kwargs(), retry_interval_s=0.1)
    try:
        drain.start()
        link.unlink()  # the device's path vanishes, as a USB adapter's does
        got: list[Record] = []
        assert poll(lambda: got.extend(drain.take()) or any(r.kind == PORT_LOST for r in got))
    finally:
        drain.stop()
        link.unlink(missing_ok=True)
        os.close(master)
        os.close(slave)
    assert ours_in_shm() == []


def drained_source(device: SimulatedDevice, on_frames=None, **kwargs) -> SerialSource:
    return SerialSource(
        device.port, PortSettings(), device.fmt, on_frames=on_frames, rate_hz=device.rate_hz,
        drain=True, retry_interval_s=0.2, **kwargs,
    )  # fmt: skip


def expected(rate_hz: float, count: int) -> np.ndarray:
    """The rates the simulated array sends for sequence numbers 0..count-1."""
    return ArraySimulator(PAPER_PRESET, rate_hz, seed=SEED).next_block(count)


@pytest.mark.slow
def test_a_drained_source_reads_every_frame_in_order():
    frames = 1500
    blocks: list[FrameBlock] = []
    device = SimulatedDevice("ascii", rate_hz=1000.0, seed=SEED, frames=frames)
    source = drained_source(device, blocks.append)
    source.start()
    device.start()
    try:
        assert poll(lambda: source.stats.frames == frames, timeout_s=20), source.stats
    finally:
        source.stop()
        device.stop()
    seq = np.concatenate([b.seq for b in blocks])
    assert np.array_equal(seq, np.arange(frames))
    np.testing.assert_array_equal(np.concatenate([b.rates for b in blocks]), expected(1000.0, frames))
    assert source.stats.dropped == 0 and source.stats.lost_bytes == 0 and source.problem is None
    assert ours_in_shm() == []


@pytest.mark.slow
def test_a_killed_reader_process_is_said_counted_and_replaced():
    device = SimulatedDevice("ascii", rate_hz=300.0, seed=SEED)
    source = drained_source(device)
    source.start()
    device.start()
    try:
        assert poll(lambda: source.stats.frames > 100, timeout_s=20)
        first = source._drain
        os.kill(first._process.pid, signal.SIGKILL)
        assert poll(lambda: source.stats.reader_restarts == 1, timeout_s=20)
        assert "stopped (exit status -9)" in source.problem
        before = source.stats.frames
        assert poll(lambda: source.stats.frames > before + 100, timeout_s=30)  # the new child reads
        stats = source.stats
        assert stats.state == "connected" and stats.reconnects == 1
        assert first.name not in ours_in_shm()  # the dead child's memory went with it
    finally:
        source.stop()
        device.stop()
    assert ours_in_shm() == []


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["ascii", "binary"])
def test_frames_lost_to_a_full_ring_are_counted_and_none_is_spliced(fmt):
    """The reader stalls 1 s with a 4 KiB ring (0.1 s of 1 kHz ASCII): bytes are lost, counted as such
    and as dropped frames, and every frame received is one the device sent (a line spliced across the
    hole would parse as a frame with another's rates: plain ASCII has no checksum to catch it)."""
    blocks: list[FrameBlock] = []
    stalled = []

    def stall_once(block: FrameBlock) -> None:
        blocks.append(block)
        if not stalled:
            stalled.append(True)
            time.sleep(1.0)

    frames = 3000
    device = SimulatedDevice(fmt, rate_hz=1000.0, seed=SEED, frames=frames)
    source = drained_source(device, stall_once, drain_bytes=4096)
    source.start()
    device.start()
    try:
        assert poll(lambda: device.finished, timeout_s=30)
        assert poll(lambda: source.stats.frames + source.stats.dropped >= frames - 1, timeout_s=20)
    finally:
        source.stop()
        device.stop()
    stats = source.stats
    assert device.counters().overflowed == 0  # the child kept the port drained: the loss is the ring's
    assert stats.lost_bytes > 0 and stats.dropped > 0
    seq = np.concatenate([b.seq for b in blocks])
    assert np.all(np.diff(seq) > 0)
    sent = expected(1000.0, int(seq[-1]) + 1)[seq]
    if fmt == "binary":
        sent = sent.astype(np.float32).astype(float)
    np.testing.assert_array_equal(np.concatenate([b.rates for b in blocks]), sent)
