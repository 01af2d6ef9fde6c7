"""``vgyro simulate`` refuses a length beyond what it can hold, at once and in one line."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from vgyro_gui.commands.simulate import MAX_SAMPLES


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seconds", "1e9"], "--seconds 1e+09 at 100 Hz: 1e+11 samples per gyro, more than the 5e+07"),
        (["--samples", str(MAX_SAMPLES + 1)], f"--samples {MAX_SAMPLES + 1}: "),
    ],
)
def test_a_length_beyond_the_limit_is_refused_before_any_work(tmp_path, args, message):
    started = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "simulate", *args, "-o", str(tmp_path / "big.csv")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2 and proc.stderr.startswith("error: ") and proc.stderr.count("\n") == 1
    assert message in proc.stderr, proc.stderr
    assert time.monotonic() - started < 20 and not (tmp_path / "big.csv").exists()
