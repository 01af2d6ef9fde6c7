"""``vgyro record`` on a scripted fake device (gyro1 = the index of the frame sent): ``--seconds`` is host
time, so a counter glitch neither shortens the recording nor invents lost frames; an existing sidecar is
never replaced without ``--force``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from tests.acquisition.scripted_device import Script, ScriptedDevice
from tests.commands.test_record import start_record
from vgyro_gui.acquisition.protocol import AsciiFormat
from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.io.loader import load_recording

RATE_HZ = 500.0


def test_a_counter_glitch_does_not_end_the_recording_early(tmp_path):
    # one frame 3,000 ahead (6 s at 500 Hz) 0.4 s in: read as lost frames it ended a 1 s recording there
    script = Script(AsciiFormat(), RATE_HZ).frames(200).frames(1, seq=200 + 3000).frames(500, seq=201)
    device = ScriptedDevice(script)
    out = tmp_path / "glitch.csv"
    try:
        proc = start_record(device.port, out, "--rate", "500", "--seconds", "1", "--json")
        device.start()
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        device.close()
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["frames"] == 500 and summary["dropped"] == 0
    recording = load_recording(out)
    np.testing.assert_array_equal(recording.gyros[:, 0], np.arange(500))
    np.testing.assert_allclose(recording.t, np.arange(500) / RATE_HZ, atol=1e-9)
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["complete"] and meta["gaps"] == []


def test_an_existing_sidecar_is_neither_replaced_nor_deleted_without_force(tmp_path):
    out = tmp_path / "new.csv"
    sidecar = sidecar_path(out)
    sidecar.write_text('{"mine": true}\n')
    device = ScriptedDevice(Script(AsciiFormat(), RATE_HZ))
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "record", "--port", device.port, "-o", str(out),
             "--seconds", "1"],
            capture_output=True, text=True, timeout=30,
        )  # fmt: skip
    finally:
        device.close()
    stderr = proc.stderr
    assert proc.returncode == 2 and stderr.startswith("error: ") and stderr.count("\n") == 1, stderr
    assert "new.csv.json: file already exists" in stderr and "--force" in stderr
    assert sidecar.read_text() == '{"mine": true}\n' and not out.exists()
