"""``vgyro serve-sim`` as a user runs it: a subprocess whose first stdout line is a port to open."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time

import pytest
import serial

from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, make_parser


def first_line(proc: subprocess.Popen, timeout: float) -> str:
    ready, _, _ = select.select([proc.stdout], [], [], timeout)
    assert ready, f"no port path on stdout within {timeout} s"
    return proc.stdout.readline().decode().strip()


@pytest.mark.parametrize(
    ("options", "fmt"),
    [
        (["--checksum", "--garbage", "0.05"], AsciiFormat(checksum=True)),
        (["--format", "binary"], BinaryFormat()),
    ],
)
def test_serves_frames_until_sigterm(options, fmt):
    proc = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--rate", "200", "--seed", "1", *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        path = first_line(proc, timeout=20.0)
        assert os.path.exists(path)
        parser = make_parser(fmt)
        frames = []
        with serial.Serial(path, timeout=0.05) as port:
            deadline = time.monotonic() + 10
            while len(frames) < 50:
                assert time.monotonic() < deadline, "no frames from serve-sim"
                frames += parser.feed(port.read(512))
        seqs = [f.seq for f in frames]
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
        assert parser.stats.checksum_errors == 0
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert "frames sent" in proc.stderr.read().decode()
    assert not os.path.exists(path)


def test_sigint_exits_cleanly_and_bad_options_are_one_line_errors():
    proc = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "serve-sim"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    path = first_line(proc, timeout=20.0)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=10) == 0
    assert not os.path.exists(path)
    bad = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--garbage", "1.5"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.startswith("error: garbage") and len(bad.stderr.splitlines()) == 1
    bad = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--format", "binary", "--checksum"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: --checksum is for the ascii format")
