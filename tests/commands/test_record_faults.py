"""``vgyro record`` tells the truth when things go wrong: a device that stops early, a file that
cannot grow, no frame at all, a rate far from --rate, options out of range (real processes, real
pseudo-terminals)."""

from __future__ import annotations

import json
import re
import resource
import signal
import subprocess
import sys

import pytest

from vgyro_gui.acquisition.protocol import AsciiFormat
from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.cli import main
from vgyro_gui.commands.record import EXIT_INCOMPLETE
from vgyro_gui.io.loader import load_recording

SEED = 7


def record(
    port: str, out, *args: str, preexec_fn=None, timeout_s: float = 60.0
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "record", "--port", port, "-o", str(out), *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        preexec_fn=preexec_fn,
    )


def record_from_start(device: SimulatedDevice, out, *args: str) -> tuple[int, str, str]:
    """``vgyro record`` on ``device``, started once the port is open (every frame is read)."""
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "vgyro_gui", "record", "--port", device.port, "-o", str(out), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        first = proc.stderr.readline()
        assert "open: recording" in first
        device.start()
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        device.stop()
    return proc.returncode, stdout, first + stderr


def test_a_device_that_stops_early_is_an_incomplete_recording_with_exit_3(tmp_path):
    out = tmp_path / "short.csv"
    device = SimulatedDevice("ascii", rate_hz=100.0, seed=SEED, frames=60)
    code, stdout, stderr = record_from_start(device, out, "--seconds", "1", "--json")
    assert code == EXIT_INCOMPLETE, stderr
    assert "stopped after 0.60 s of the 1 s asked for" in stderr
    assert json.loads(stdout)["frames"] == 60
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] is False and "device stopped sending" in meta["note"]
    assert load_recording(out).samples == 60


def _small_file_limit() -> None:
    """In the child: files may not grow past 20 kB (as on a full disk; EFBIG instead of ENOSPC)."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))


def test_a_file_that_cannot_grow_names_the_file_prints_the_counters_and_keeps_the_rows(tmp_path):
    out = tmp_path / "full.csv"
    with SimulatedDevice("ascii", rate_hz=400.0, seed=SEED) as device:
        proc = record(device.port, out, "--rate", "400", "--seconds", "30", preexec_fn=_small_file_limit)
    assert proc.returncode == 2, proc.stderr
    error = proc.stderr.strip().splitlines()[-1]
    assert error.startswith(f"error: {out}: recording stopped: File too large (") and "frames" in error
    assert "recorded " in proc.stderr and " dropped, " in proc.stderr  # the counters line
    recording = load_recording(out)  # every row that reached the file is readable
    assert recording.samples > 100
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] is False and "File too large" in meta["note"]


def test_a_full_disk_from_the_start_leaves_no_empty_file(full_filesystem):
    out = full_filesystem / "nothing.csv"  # every write there fails with ENOSPC
    with SimulatedDevice("ascii", rate_hz=100.0, seed=SEED) as device:
        proc = record(device.port, out, "--seconds", "1", "--force")
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {out}: cannot write the recording: No space left on device"
    assert not out.exists() and not sidecar_path(out).exists()


def test_no_frame_leaves_no_header_only_file(tmp_path):
    out = tmp_path / "silent.csv"
    with SimulatedDevice("ascii", rate_hz=100.0, seed=SEED, frames=0) as device:
        proc = record(device.port, out, "--seconds", "1", "--wait", "1")
    assert proc.returncode == 2
    assert "no ascii frame received in 1 s" in proc.stderr and f"{out} removed" in proc.stderr
    assert not out.exists() and not sidecar_path(out).exists()


def test_checksummed_lines_are_read_with_checksum_and_a_rate_far_from_rate_is_warned(tmp_path):
    out = tmp_path / "fast.csv"
    device = SimulatedDevice(AsciiFormat(checksum=True), rate_hz=300.0, seed=SEED)
    # 15 s of t at --rate 100: 1,500 frames, 5 s of host time at 300 Hz (the rate is judged on 1 s or
    # more after the first 0.5 s, and a loaded machine may deliver the first second in one burst)
    code, stdout, stderr = record_from_start(device, out, "--checksum", "--rate", "100", "--seconds", "15")
    assert code == 0, stderr
    assert load_recording(out).samples == 1500
    assert "0 parse errors, 0 checksum errors" in stderr
    said = re.search(r"frames came at ([0-9.]+) Hz by the host clock, not the 100 Hz of --rate", stderr)
    assert said is not None, stderr
    assert float(said.group(1)) == pytest.approx(300.0, rel=0.05)  # 299.9 or 300.2: both the device's


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["record", "--port", "/dev/null", "--seconds", "inf", "-o", "x.csv"], "--seconds inf: expected"),
        (["record", "--port", "/dev/null", "--seconds", "nan", "-o", "x.csv"], "--seconds nan: expected"),
        (["record", "--port", "/dev/null", "--seconds", "1", "--rate", "1e9", "-o", "x.csv"], "1e+09 Hz"),
        (["serve-sim", "--rate", "1e9"], "--rate 1e+09: expected 0.001 to 100000 frames per second"),
        (["serve-sim", "--rate", "0"], "--rate 0: expected"),
    ],
)
def test_option_ranges_are_checked_before_anything_starts(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "x.csv").exists()
