"""The recorder keeps time: a hand-made device on a real pseudo-terminal falls silent, restarts its
counter or loses more frames than the counter tells, and the recording shows each as a gap in ``t``
placed by the host clock and listed in the sidecar, never spliced."""

from __future__ import annotations

import json
import os
import threading
import time
import tty

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import AsciiFormat, Frame
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.io.loader import load_recording


class HandMadeDevice:
    """A pty whose master side sends ASCII frames on a schedule: ``(first seq, count)`` runs at
    ``rate_hz``, with a pause of ``pause_s`` before each run after the first."""

    def __init__(self, runs: list[tuple[int, int, float]], rate_hz: float) -> None:
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.port = os.ttyname(slave)
        self._slave = slave
        self.runs, self.rate_hz = runs, rate_hz
        self.fmt = AsciiFormat()
        self.sent = 0
        self._thread = threading.Thread(target=self._send, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def _send(self) -> None:
        due = time.monotonic()
        for first, count, pause_s in self.runs:
            due += pause_s
            for k in range(count):
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                rates = (0.01 * k, -0.02 * k, 0.5)
                os.write(self.master, self.fmt.encode(Frame(first + k, rates)))
                self.sent += 1
                due += 1.0 / self.rate_hz

    @property
    def finished(self) -> bool:
        return not self._thread.is_alive()

    def close(self) -> None:
        os.close(self.master)
        os.close(self._slave)


def record(device: HandMadeDevice, path, rate_hz: float) -> SerialSource:
    recorder = Recorder(path, 3, rate_hz, "ascii", PortSettings(), port=device.port)
    source = SerialSource(device.port, PortSettings(), device.fmt, on_frames=recorder.submit, rate_hz=rate_hz)
    source.start()
    device.start()
    try:
        assert poll(lambda: device.finished, timeout_s=40)
        assert poll(lambda: source.stats.frames == device.sent)
    finally:
        source.stop()
        recorder.close()
        device.close()
    return source


@pytest.mark.slow
def test_silence_then_a_counter_restart_is_a_gap_of_the_real_length(tmp_path):
    # 1,000 frames at 100 Hz, 3 s of silence, the counter restarts at 0, 500 frames: 18 s in all
    device = HandMadeDevice([(0, 1000, 0.0), (0, 500, 3.0)], rate_hz=100.0)
    path = tmp_path / "restart.csv"
    source = record(device, path, 100.0)
    recording = load_recording(path)
    assert recording.samples == 1500
    span = recording.t[-1] - recording.t[0] + 0.01
    print(f"span {span:.3f} s, host span {recording.host_t[-1] - recording.host_t[0] + 0.01:.3f} s")
    assert span == pytest.approx(18.0, abs=0.4)  # the silence is timed by the host: reads may lag
    assert np.all(np.diff(recording.t) > 0)
    (gap,) = recording.gaps
    assert gap.index == 1000 and gap.t_after - gap.t_before == pytest.approx(3.01, abs=0.4)
    meta = json.loads(sidecar_path(path).read_text())
    (listed,) = meta["gaps"]
    assert listed["reason"] == "restart" and not listed["reconnect"]
    assert listed["t_after"] - listed["t_before"] == pytest.approx(3.01, abs=0.4)
    assert listed["host_t_after"] - listed["host_t_before"] == pytest.approx(3.01, abs=0.4)
    assert source.stats.gaps[0].reason == "restart"
    # the rates are the frames' own, in order: nothing spliced, nothing invented
    k = np.r_[np.arange(1000), np.arange(500)]
    np.testing.assert_allclose(recording.gyros[:, 0], 0.01 * k, atol=1e-9)


def test_a_silence_with_the_counter_paused_is_a_gap_placed_by_host_time(tmp_path):
    # the counter goes on from where it stopped (2.5 s of silence at 200 Hz), so only the host clock
    # shows the silence (a silence is 1 s or more: 2.5 s stays one when the reads lag)
    device = HandMadeDevice([(0, 200, 0.0), (200, 200, 2.5)], rate_hz=200.0)
    path = tmp_path / "paused.csv"
    source = record(device, path, 200.0)
    recording = load_recording(path)
    assert recording.samples == 400
    (gap,) = recording.gaps
    assert gap.t_after - gap.t_before == pytest.approx(2.505, abs=0.4)
    (listed,) = json.loads(sidecar_path(path).read_text())["gaps"]
    assert listed["reason"] == "silence"
    assert source.stats.dropped == listed["missing"] == gap.missing


def test_more_frames_lost_than_the_counter_tells_keep_their_slots(tmp_path):
    # an 8-bit counter at 200 Hz wraps every 1.28 s; 2 s of frames (400) never arrive, the counter
    # keeps counting: 400 is congruent to 144 mod 256, and the host time picks 400, not 144
    device = HandMadeDevice([(0, 200, 0.0), (600, 200, 2.0)], rate_hz=200.0)
    device.fmt = AsciiFormat(seq_modulus=256)
    path = tmp_path / "lost.csv"
    source = record(device, path, 200.0)
    recording = load_recording(path)
    assert recording.samples == 400
    np.testing.assert_array_equal(recording.seq[200:] - recording.seq[199], np.arange(401, 601))
    (listed,) = json.loads(sidecar_path(path).read_text())["gaps"]
    assert listed["reason"] == "lost" and listed["missing"] == 400 == source.stats.dropped
