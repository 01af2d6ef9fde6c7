"""Connecting flushes the backlog: what a device queued before the port was opened is thrown away
and counted apart, not read as a burst of frames (a rate of thousands of Hz, false drops)."""

from __future__ import annotations

from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import format_from_name
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice

RATE_HZ = 400.0


def test_the_backlog_before_connect_is_counted_apart_not_as_frames_rate_or_drops():
    device = SimulatedDevice(format_from_name("ascii"), rate_hz=RATE_HZ, seed=5).start()
    ring = RingBuffer(10_000, 3)
    try:
        # the device streams to a port nobody reads: a second and a half of frames queue (its start
        # takes a second or more on a busy machine, so wait for what it emitted, not for a time)
        assert poll(lambda: (c := device.counters()).frames_sent + c.queued >= 1.5 * RATE_HZ)
        source = SerialSource(
            device.port, PortSettings(), device.fmt, ring, rate_hz=RATE_HZ, drop_backlog=True
        )
        source.start()
        try:
            assert poll(lambda: source.stats.frames > 0.8 * RATE_HZ)
            stats = source.stats
            span = ring.snapshot()
        finally:
            source.stop()
    finally:
        device.stop()
    assert stats.backlog_frames + stats.flushed_bytes // 30 >= 0.5 * RATE_HZ  # the queued second
    assert stats.dropped == 0  # no frame of the live stream is missing
    assert abs(stats.rate_hz / RATE_HZ - 1.0) < 0.25  # the rate, not the burst's thousands of Hz
    assert span.t[0] == 0.0 and span.seq[0] > 0.5 * RATE_HZ  # time 0: the first live frame


def test_a_stream_at_its_rate_from_the_start_loses_no_frame():
    device = SimulatedDevice(format_from_name("ascii"), rate_hz=RATE_HZ, seed=6, frames=300)
    source = SerialSource(device.port, PortSettings(), device.fmt, rate_hz=RATE_HZ, drop_backlog=True)
    source.start()  # before the device streams: nothing queued
    device.start()
    try:
        assert poll(lambda: device.finished)
        # every frame taken, or (a device thread stalled past twice its rate at its start, on a
        # busy machine) counted as backlog: none lost unsaid
        assert poll(lambda: source.stats.frames + source.stats.backlog_frames == 300)
    finally:
        source.stop()
        device.stop()
    assert source.stats.dropped == 0 and source.stats.backlog_frames < 150
