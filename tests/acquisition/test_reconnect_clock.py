"""A device clock across a reconnection, on a real pseudo-terminal: the recording's ``t`` goes on from
the host clock (a gap of the time away, listed in the sidecar), never restarting or splicing."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import format_from_spec
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.io.loader import load_recording

RATE_HZ = 100.0
#: an 8-bit clock of 100 ticks/s wraps every 2.56 s: the reader has unwrapped it before the outage
CLOCKED = """
name = "clocked board"
header = "A5 5A"
rate_hz = 100.0
[[fields]]
name = "n"
type = "uint16"
role = "seq"
[[fields]]
name = "ticks"
type = "uint8"
role = "time"
tick_hz = 100
wrap = 256
[[fields]]
repeat = 3
fields = [{ name = "g{i}", type = "int16", role = "gyro", scale = "1/131" }]
[[fields]]
name = "crc"
type = "uint16"
role = "checksum"
algorithm = "crc-16/ccitt-false"
"""


def test_t_continues_by_host_time_after_a_reconnection(tmp_path):
    spec = tmp_path / "clocked.toml"
    spec.write_text(CLOCKED)
    fmt = format_from_spec(spec)
    device = SimulatedDevice(fmt, rate_hz=RATE_HZ, seed=7)
    path = tmp_path / "rec.csv"
    recorder = Recorder(path, 3, RATE_HZ, fmt.name, PortSettings(), port=device.port)
    source = SerialSource(device.port, PortSettings(), fmt, on_frames=recorder.submit, rate_hz=RATE_HZ)
    source.start()
    device.start()
    try:
        assert poll(lambda: source.stats.frames >= 300, timeout_s=10)  # past the clock's wrap
        device.disconnect()
        away = time.monotonic()
        assert poll(lambda: source.state == "reconnecting")
        time.sleep(0.8)
        device.reconnect()
        assert poll(lambda: source.stats.reconnects == 1, timeout_s=5)
        back = time.monotonic()
        before = source.stats.frames
        assert poll(lambda: source.stats.frames >= before + 100, timeout_s=10)
    finally:
        source.stop()
        device.stop()
        recorder.close()
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["time_source"] == "device" and meta["counters"]["rejected"] == 0
    rec = load_recording(path)
    steps = np.diff(rec.t)
    assert np.all(steps > 0)  # monotonic: no restart at zero, no splice
    assert rec.samples == source.stats.frames  # every frame kept
    big = np.flatnonzero(steps > 0.1)
    assert len(big) == 1  # one gap: the time away
    gap_s = float(steps[big[0]])
    assert 0.8 <= gap_s <= back - away + 1.0  # the real duration, by the host clock (reads may lag)
    (listed,) = meta["gaps"]
    assert listed["reconnect"] and listed["t_after"] - listed["t_before"] == pytest.approx(gap_s)
    # elsewhere the device's own clock: steps of its 10 ms ticks
    assert np.allclose(np.delete(steps, big[0]), 0.01, atol=1e-9)
