"""vgyro analyze --json on a recording with a tone (issue 26)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects

RATE = 100.0


def test_the_tone_is_reported_on_its_gyro_only(tmp_path, capsys):
    samples = 60_000  # 10 min
    toned = simulate_array([GyroNoise(N=0.3)], samples, RATE, seed=1, effects=SensorEffects(tone_deg_s=0.05))
    clean = simulate_array([GyroNoise(N=0.3)], samples, RATE, seed=2)
    path = tmp_path / "tone.csv"
    table = np.column_stack([np.arange(samples) / RATE, clean, toned])
    np.savetxt(path, table, delimiter=",", header="t,gyro_x,gyro_z", comments="", fmt="%.6g")
    assert main(["analyze", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    x, z = doc["gyros"]
    assert "sinusoid" not in x["coefficients"] and x["tones"] == []
    sinusoid = z["coefficients"]["sinusoid"]
    assert sinusoid["unit"] == "deg/s" and sinusoid["value"] == pytest.approx(0.05, rel=0.2)
    assert sinusoid["frequency_hz"] == pytest.approx(19.6, rel=0.05) and sinusoid["sigma"] > 0
    assert z["tones"][0]["p_value"] < 1e-6
    assert "gyro_z: a tone at 19.6 Hz (0.0" in captured.err and "deg/s) is part of the model" in captured.err
    assert "slope falls" in captured.err and "output filter" not in captured.err  # the cut names the tone
    assert "gyro_x: a tone" not in captured.err
