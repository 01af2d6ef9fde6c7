"""The recorder's time base, live: a scripted fake device on a real pty (gyro1 = the index of the frame
sent) glitches its counter, restarts it, jumps it, stalls, falls silent, sends line noise, junk that
parses, a device clock that glitches or ticks coarsely, and rates that are no gyro's. Every case: no real
frame lost, none invented, each row's t the time of its frame's slot, and the file loads."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from polling import poll

from tests.acquisition.scripted_device import Script, ScriptedDevice
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.time_base import LATENCY_TOLERANCE_S
from vgyro_gui.io.loader import load_recording

RATE_HZ = 500.0


def record(script: Script, path, settle_s: float = 0.3):
    """Record the script through SerialSource and Recorder; returns (recording, sidecar, source stats)."""
    device = ScriptedDevice(script)
    recorder = Recorder(path, 3, script.rate_hz, script.fmt.name, PortSettings(), port=device.port)
    source = SerialSource(
        device.port, PortSettings(), script.fmt, on_frames=recorder.submit, rate_hz=script.rate_hz
    )
    source.start()
    device.start()
    try:
        assert poll(lambda: device.finished, timeout_s=30)
        time.sleep(settle_s)  # the last reads come in (and held frames are released)
    finally:
        source.stop()
        recorder.close()
        device.close()
    return load_recording(path), json.loads(sidecar_path(path).read_text()), source.stats


def assert_traced(recording, script: Script, t_tolerance: float = 1e-6) -> None:
    """Every real frame once, in order, at its slot's time; nothing else."""
    index = np.array([k for k, _ in script.expected])
    t = np.array([t for _, t in script.expected])
    got = recording.gyros[:, 0]
    np.testing.assert_array_equal(got, index)
    error = np.abs((recording.t - recording.t[0]) - (t - t[0]))
    assert error.max() <= t_tolerance, f"t off by {error.max():.4f} s at row {int(error.argmax())}"


def ascii_script() -> Script:
    return Script(AsciiFormat(), RATE_HZ)


def test_a_counter_glitch_of_one_frame_is_that_frame_in_its_slot(tmp_path):
    script = ascii_script().frames(300).frames(1, seq=300 + 3000).frames(300, seq=301)
    recording, meta, stats = record(script, tmp_path / "glitch.csv")
    assert_traced(recording, script)
    assert recording.gaps == () and meta["gaps"] == [] and meta["complete"]
    assert stats.dropped == 0 and stats.glitches == 1


def test_a_counter_that_jumps_for_good_invents_no_lost_frames(tmp_path):
    script = ascii_script().frames(300).frames(300, seq=300 + 3000)
    recording, meta, stats = record(script, tmp_path / "jump.csv")
    assert_traced(recording, script)
    assert recording.gaps == () and stats.dropped == 0


def test_a_counter_restarting_at_zero_just_before_its_wrap_is_no_loss(tmp_path):
    # 65,099 then 0: modulo 65,536 that is 437 frames ahead, which host time does not show
    script = ascii_script().frames(200, seq=65_099 - 199).frames(300, seq=0)
    recording, meta, stats = record(script, tmp_path / "restart.csv")
    assert_traced(recording, script)
    assert recording.gaps == () and stats.dropped == 0


def test_a_junk_line_that_parses_as_a_frame_is_not_recorded(tmp_path):
    script = ascii_script().frames(300).junk_frame(seq=41_000).frames(300)
    recording, meta, stats = record(script, tmp_path / "junk.csv")
    assert_traced(recording, script)
    assert stats.intruders == 1 and stats.dropped == 0


def test_a_stall_then_the_burst_of_its_frames_is_buffered_frames_not_a_gap(tmp_path):
    script = ascii_script().frames(300).stall().frames(750).burst().frames(300)
    recording, meta, stats = record(script, tmp_path / "stall.csv")
    assert_traced(recording, script)
    assert recording.gaps == () and meta["gaps"] == [] and stats.dropped == 0


def test_a_silence_with_the_counter_paused_is_a_gap_of_its_length(tmp_path):
    script = ascii_script().frames(300).pause(1.5).frames(300)
    recording, meta, stats = record(script, tmp_path / "silence.csv", settle_s=2.5)
    assert_traced(recording, script, t_tolerance=LATENCY_TOLERANCE_S)
    (gap,) = meta["gaps"]
    assert gap["reason"] == "silence" and gap["t_after"] - gap["t_before"] == pytest.approx(1.5, abs=0.3)


def test_line_noise_instead_of_frames_is_a_gap_not_cut_out_of_time(tmp_path):
    script = ascii_script().frames(300).noise(1.5).frames(300)
    recording, meta, stats = record(script, tmp_path / "noise.csv", settle_s=2.5)
    assert_traced(recording, script, t_tolerance=LATENCY_TOLERANCE_S)
    (gap,) = meta["gaps"]
    assert gap["t_after"] - gap["t_before"] == pytest.approx(1.5, abs=0.3)


def test_frames_lost_with_the_counter_counting_are_a_gap_by_the_counter(tmp_path):
    script = ascii_script().frames(300).pause(1.2, counting=True).frames(300)
    recording, meta, stats = record(script, tmp_path / "lost.csv")
    assert_traced(recording, script)
    (gap,) = recording.gaps
    assert gap.missing == 600 == stats.dropped


def test_one_device_time_stamp_far_ahead_shifts_nothing(tmp_path):
    fmt = AsciiFormat(device_time=True)
    glitch = {400}
    script = Script(fmt, RATE_HZ).frames(800, device_t=lambda s: s / RATE_HZ + (20.0 if s in glitch else 0.0))
    recording, meta, stats = record(script, tmp_path / "device_t.csv")
    assert_traced(recording, script)
    assert recording.gaps == () and meta["time_source"] == "device"
    assert stats.device_time_rejected >= 1


def test_a_device_clock_coarser_than_the_frames_drops_no_frame(tmp_path):
    fmt = AsciiFormat(device_time=True)
    script = Script(fmt, RATE_HZ).frames(1000, device_t=lambda s: float(np.floor(s / RATE_HZ / 0.5) * 0.5))
    recording, meta, stats = record(script, tmp_path / "coarse.csv")
    assert_traced(recording, script)
    assert meta["counters"]["rejected"] == 0 and stats.device_time_rejected >= 990


def test_rates_that_are_no_gyros_are_missing_for_their_channel_and_the_file_loads(tmp_path):
    bad = {100: (np.nan, 1.0, 2.0), 200: (np.inf, -np.inf, 3.0), 300: (3.4e38, 1.0, 1.0), 400: (np.nan,) * 3}

    def rates(index: int) -> tuple[float, float, float]:
        return bad.get(index, (float(index), 0.0, 0.0))

    script = Script(BinaryFormat(), RATE_HZ).frames(500, rates=rates)
    recording, meta, stats = record(script, tmp_path / "values.csv")
    assert recording.samples == 499  # the frame with no valid rate at all is left out, and counted
    assert meta["counters"]["invalid_frames"] == 1
    assert meta["invalid_values"] == {"gyro1": 4, "gyro2": 2, "gyro3": 1}  # the left-out frame too
    rows = {int(i): row for i, row in zip(np.round(recording.t * RATE_HZ), recording.gyros)}
    assert np.isnan(rows[100][0]) and rows[100][1] == 1.0
    assert np.isnan(rows[200][:2]).all() and rows[200][2] == 3.0
    assert np.isnan(rows[300][0]) and 400 not in rows
    assert meta["complete"]


def test_an_ascii_rate_beyond_any_gyro_is_missing(tmp_path):
    script = ascii_script().frames(300, rates=lambda i: (2e6 if i == 150 else float(i), 0.0, 0.0))
    recording, meta, _ = record(script, tmp_path / "big.csv")
    assert recording.samples == 300 and np.isnan(recording.gyros[150, 0])
    assert meta["invalid_values"]["gyro1"] == 1
