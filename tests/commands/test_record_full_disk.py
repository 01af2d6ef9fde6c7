"""``vgyro record`` onto a real full filesystem (a 64 kB tmpfs mounted for the test): the error names
the file, the counters are printed, every row written stays readable and the sidecar says so.

Mounting needs root (or CAP_SYS_ADMIN); without it the test is skipped with the reason.
"""

from __future__ import annotations

import json
import subprocess
import sys

from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.io.loader import load_recording


def test_recording_until_the_disk_is_full_keeps_every_row_and_says_why(small_filesystem):
    out = small_filesystem / "rec.csv"
    with SimulatedDevice("ascii", rate_hz=400.0, seed=7) as device:
        proc = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "record", "--port", device.port, "-o", str(out)]
            + ["--rate", "400", "--seconds", "60"],
            capture_output=True,
            text=True,
            timeout=90,
        )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    error = lines[-1]
    assert error.startswith(f"error: {out}: recording stopped: No space left on device ("), error
    in_file = int(error.split("(")[1].split()[0])
    received = int(error.split(" of ")[1].split()[0])
    assert any(line.startswith(f"recorded {received} frames") and " dropped, " in line for line in lines)
    text = out.read_bytes()
    assert len(text) > 40_000  # the disk filled: 64 kB less the sidecar's block
    assert text.endswith(b"\n")  # a row the error cut short is not left to parse as a wrong value
    recording = load_recording(out)  # every complete row that reached the disk is there
    assert recording.samples == in_file <= received
    assert recording.seq[-1] - recording.seq[0] == in_file - 1  # no row lost inside the file
    meta = json.loads(sidecar_path(out).read_text())  # rewritten in place: no room for a temporary
    assert meta["complete"] is False and "No space left on device" in meta["note"]
    assert sorted(p.name for p in small_filesystem.iterdir()) == ["rec.csv", "rec.csv.json"]  # no .tmp
