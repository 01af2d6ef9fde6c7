"""What the reader tells an operator about the link: bytes arriving but no valid frame (wrong format
or baud), the share of bytes that parse, the raw tap, and sending a start command; all on real ptys."""

from __future__ import annotations

import os
import time
import tty

import numpy as np
import pytest
from mimu_decode import SPEC
from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import BinaryFormat, format_from_name, format_from_spec
from vgyro_gui.acquisition.serial_source import NO_FRAMES_S, TAP_BYTES, SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.errors import DeviceError


def test_an_ascii_device_read_as_binary_is_diagnosed_and_its_bytes_shown():
    with SimulatedDevice("ascii", rate_hz=200.0, seed=1) as device:
        source = SerialSource(device.port, PortSettings(), BinaryFormat())
        with source:
            assert poll(lambda: source.diagnosis().bytes_received > 0)
            early = source.diagnosis()
            assert not early.no_valid_frames  # not yet 2 s
            assert poll(lambda: source.diagnosis().no_valid_frames, timeout_s=NO_FRAMES_S + 5)
            diagnosis = source.diagnosis()
            tail, total = source.raw_tail()
        assert source.stats.frames == 0 and diagnosis.since_frame_s is None
        assert diagnosis.parsed_share == 0.0 and diagnosis.bytes_received >= total > 1000
        assert len(tail) == min(total, TAP_BYTES) and b"\r\n" in tail and tail.count(b",") > 10


def test_the_right_format_parses_every_byte_and_is_not_flagged():
    with SimulatedDevice("ascii", rate_hz=200.0, seed=1) as device:
        with SerialSource(device.port, PortSettings(), format_from_name("ascii")) as source:
            assert poll(lambda: source.stats.frames > 100)
            diagnosis = source.diagnosis()
    assert diagnosis.parsed_share == pytest.approx(1.0) and not diagnosis.no_valid_frames
    assert diagnosis.since_frame_s is not None and diagnosis.since_frame_s < 1.0
    # 2 s later, silence is not "bytes but no frames": nothing arrives at all
    later = source.diagnosis(now=time.monotonic() + 10)
    assert not later.no_valid_frames


def test_send_writes_to_the_device_and_a_closed_port_refuses():
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        source = SerialSource(os.ttyname(slave), PortSettings(), format_from_name("ascii"))
        with pytest.raises(DeviceError, match="not connected"):
            source.send(b"x")
        with source:
            source.send(b"START\r\n")
            source.send(bytes.fromhex("aa 01 ff"))
            got = b""
            deadline = time.monotonic() + 5
            while len(got) < 10 and time.monotonic() < deadline:
                got += os.read(master, 64)
        assert got == b"START\r\n\xaa\x01\xff"
    finally:
        os.close(master)
        os.close(slave)


def test_a_described_board_hands_its_other_channels_to_on_frames():
    fmt = format_from_spec(SPEC)
    blocks = []
    with SimulatedDevice(fmt, rate_hz=100.0, seed=2) as device:
        with SerialSource(device.port, PortSettings(), fmt, on_frames=blocks.append, rate_hz=100.0) as source:
            assert poll(lambda: source.stats.frames >= 50)
    rates = np.concatenate([b.rates for b in blocks])
    aux = np.concatenate([b.aux for b in blocks])
    assert rates.shape[1] == 24 and aux.shape == (len(rates), 24)
    assert np.allclose(aux[:, 2], 9.80665, atol=0.2) and np.allclose(aux[:, 0], 0.0, atol=0.2)  # acc1 z, x
    assert source.ring.n_channels == 24
