"""``vgyro record`` as a real process on the SimulatedDevice's pseudo-terminal: whole streams, damaged
streams, signals, and kill -9 leaving a file that loads."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.commands.record import EXIT_INCOMPLETE
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.io.loader import load_recording

SEED = 99


def start_record(port: str, out, *args: str) -> subprocess.Popen:
    """``vgyro record`` on ``port``; returns once it has the port open (its first stderr line)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "record", "--port", port, "-o", str(out), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    first = proc.stderr.readline()
    assert "open: recording" in first, first + proc.stderr.read()
    return proc


def finish(proc: subprocess.Popen, timeout_s: float = 30.0) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout_s)
    return proc.returncode, out, err


def rows_in(path) -> int:
    """Complete data rows in a CSV being written (header and comments excluded)."""
    text = path.read_text() if path.exists() else ""
    return max(0, text.count("\n") - 5)  # 4 comment lines and the header


def assert_rates_are_the_devices(recording, rate_hz: float, float32: bool = False) -> None:
    seq = np.asarray(recording.seq)
    sent = ArraySimulator(PAPER_PRESET, rate_hz, seed=SEED).next_block(int(seq[-1]) + 1)[seq]
    if float32:
        sent = sent.astype(np.float32).astype(float)
    np.testing.assert_allclose(recording.gyros, sent, rtol=1e-8, atol=0)


def test_ten_seconds_of_a_clean_stream_are_recorded_whole(tmp_path):
    out = tmp_path / "clean.csv"
    # the device starts once the port is open: into a port nobody reads yet frames queue in the pty,
    # and pyserial's flush at the open can leave the end of one of them, a parse error; likelier the
    # longer the open takes (a process of its own drains the port: 0.2-2 s to start on a loaded machine)
    device = SimulatedDevice("ascii", rate_hz=100.0, seed=SEED)
    try:
        proc = start_record(device.port, out, "--seconds", "10", "--json")
        device.start()
        code, stdout, stderr = finish(proc)
        sent = device.counters()
    finally:
        device.stop()
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert summary["frames"] == 1000 and summary["seconds"] == pytest.approx(10.0)
    assert (summary["dropped"], summary["parse_errors"], summary["reconnects"]) == (0, 0, 0)
    assert "s of 10 s:" in stderr  # a progress line
    assert sent.corrupted == sent.dropped == 0
    recording = load_recording(out)
    assert recording.samples == 1000 and recording.warnings == () and recording.gaps == ()
    assert np.all(np.diff(recording.t) > 0) and np.all(np.diff(recording.host_t) >= 0)
    np.testing.assert_array_equal(np.diff(recording.seq), 1)
    np.testing.assert_allclose(recording.t, np.arange(1000) / 100.0, atol=1e-9)
    assert recording.host_t[-1] == pytest.approx(9.99, abs=1.5)  # read times: a loaded start lags
    assert_rates_are_the_devices(recording, 100.0)
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] and meta["counters"]["frames"] == 1000


def test_junk_and_corruption_every_intact_frame_recorded_the_rest_counted_as_dropped(tmp_path):
    out = tmp_path / "damaged.csv"
    rate, frames = 200.0, 400
    device = SimulatedDevice("binary", rate_hz=rate, seed=SEED, frames=frames, garbage=0.05, corrupt=0.05)
    try:
        proc = start_record(
            device.port, out, "--format", "binary", "--rate", "200", "--seconds", "2", "--json"
        )
        device.start()
        code, stdout, stderr = finish(proc)
        sent = device.counters()
    finally:
        device.stop()
    # the window ends at sequence number 399: if that frame was corrupted, the device fell silent
    # before the window filled, and the recording says it is incomplete (exit 3)
    assert code in (0, EXIT_INCOMPLETE), stderr
    assert json.loads(sidecar_path(out).read_text())["complete"] is (code == 0)
    summary = json.loads(stdout)
    assert sent.sequence_numbers == frames and sent.corrupted > 5 and sent.overflowed == sent.offline == 0
    recording = load_recording(out)
    assert summary["frames"] == recording.samples == sent.intact
    unseen_at_ends = int(recording.seq[0]) + (frames - 1 - int(recording.seq[-1]))
    assert summary["dropped"] + unseen_at_ends == sent.corrupted + sent.dropped
    assert summary["frames"] + summary["dropped"] == recording.seq[-1] - recording.seq[0] + 1
    assert summary["parse_errors"] > 0 and summary["checksum_errors"] >= sent.corrupted
    assert_rates_are_the_devices(recording, rate, float32=True)


def test_kill_9_leaves_a_file_that_loads_missing_at_most_about_a_second(tmp_path):
    out = tmp_path / "killed.csv"
    with SimulatedDevice("ascii", rate_hz=100.0, seed=SEED) as device:
        proc = start_record(device.port, out, "--seconds", "60")
        try:
            assert poll(lambda: rows_in(out) >= 150)
            # kill between two syncs, not just after one
            due = device.counters().sequence_numbers
            assert poll(lambda: device.counters().sequence_numbers >= due + 37)
        finally:
            due_at_kill = device.counters().sequence_numbers
            proc.kill()
            proc.communicate(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    recording = load_recording(out)
    lost = due_at_kill - 1 - int(recording.seq[-1])
    print(f"kill -9: {recording.samples} rows kept, {lost} frames ({lost / 100.0:.2f} s) lost")
    assert recording.samples >= 150 and np.all(np.diff(recording.t) > 0)
    # about a second at 100 Hz (the recorder syncs every 0.5 s), plus what a starved reader had not read
    assert 0 <= lost <= 200
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] is False and meta["counters"]["frames"] >= 100


def test_sigterm_stops_cleanly_and_keeps_the_recording(tmp_path):
    out = tmp_path / "stopped.csv"
    with SimulatedDevice("ascii", rate_hz=100.0, seed=SEED) as device:
        proc = start_record(device.port, out, "--seconds", "60", "--json")
        assert poll(lambda: rows_in(out) >= 50)
        proc.send_signal(signal.SIGTERM)
        code, stdout, stderr = finish(proc)
    assert code == EXIT_INCOMPLETE, stderr  # stopped before the 60 s asked for
    assert "SIGTERM: stopped after" in stderr and "complete: false" in stderr
    summary = json.loads(stdout)
    recording = load_recording(out)
    assert summary["frames"] == recording.samples >= 50 and summary["dropped"] == 0
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] is False and meta["note"].startswith("SIGTERM: stopped after")


def test_an_existing_file_is_kept_without_force(tmp_path):
    out = tmp_path / "precious.csv"
    out.write_text("t,gyro1\n0,1\n")
    with SimulatedDevice("ascii", rate_hz=100.0, seed=SEED) as device:
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "vgyro_gui",
                "record",
                "--port",
                device.port,
                "--seconds",
                "1",
                "-o",
                str(out),
            ],
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {out}: file already exists (use --force to overwrite it)"
    assert out.read_text() == "t,gyro1\n0,1\n"


def test_a_missing_port_is_one_error_line_and_leaves_no_file(tmp_path):
    out = tmp_path / "never.csv"
    port = tmp_path / "ttyGONE"
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "record", "--port", str(port), "--seconds", "1", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {port}: cannot open the serial port: No such file or directory"
    assert not out.exists() and not sidecar_path(out).exists()
