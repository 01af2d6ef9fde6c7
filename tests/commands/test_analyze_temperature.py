"""vgyro analyze / fuse on a recording with a temperature column (issue 26)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects

RATE = 10.0
SAMPLES = int(4 * 3600 * RATE)


@pytest.fixture(scope="module")
def thermal_csv(tmp_path_factory):
    effects = SensorEffects(
        thermal_deg_h_per_degc=40.0, thermal_lag_s=300.0, temp_swing_degc=5.0, temp_cycle_s=8 * 3600.0
    )  # half a cycle over the record: a slow warming that reads as K and R
    return _write(
        tmp_path_factory.mktemp("thermal") / "thermal.csv", effects, GyroNoise(N=0.5, B=2.0), SAMPLES, 2
    )


def _write(path, effects: SensorEffects, noise: GyroNoise, samples: int, seed: int):
    """Two simulated gyros with ``effects`` and the temperature column, as a CSV at ``path``."""
    rates = simulate_array([noise] * 2, samples, RATE, seed=seed, effects=effects)
    t = np.arange(samples) / RATE
    table = np.column_stack([t, rates, effects.temperature_degc(t)])
    np.savetxt(path, table, delimiter=",", header="t,gyro1,gyro2,temp [C]", comments="", fmt="%.6g")
    return path


def _json(capsys, *args):
    assert main(["analyze", *map(str, args), "--json"]) == 0
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


def test_each_gyro_gets_its_temperature_entry_and_a_note(thermal_csv, capsys):
    doc, err = _json(capsys, thermal_csv)
    for g in doc["gyros"]:
        temp = g["temperature"]
        assert temp["sensitivity"]["unit"] == "deg/h/degC" and temp["follows"]
        assert temp["lagged"]["sensitivity"]["value"] == pytest.approx(40.0, rel=0.1)
        assert abs(temp["correlation"]) > 0.5
    assert "follows temperature" in err
    assert doc["settings"]["temp_compensate"] is False


def test_temp_compensate_removes_the_drift_from_k_and_r(thermal_csv, capsys):
    raw, _ = _json(capsys, thermal_csv)
    done, err = _json(capsys, thermal_csv, "--temp-compensate")
    assert "--temp-compensate: the thermal model" in err and done["settings"]["temp_compensate"]
    for before, after in zip(raw["gyros"], done["gyros"]):
        cb, ca = before["coefficients"], after["coefficients"]
        assert cb["rate_random_walk"]["value"] is not None or cb["rate_ramp"]["value"] is not None
        assert ca["rate_random_walk"]["value"] is None and ca["rate_ramp"]["value"] is None
        assert ca["angle_random_walk"]["value"] == pytest.approx(cb["angle_random_walk"]["value"], rel=0.02)
        assert before["allan"]["adev"][-1] > 2 * after["allan"]["adev"][-1]  # the long-tau deviation falls


def test_temp_compensate_without_a_temperature_column_is_one_line(tmp_path, capsys):
    path = tmp_path / "plain.csv"
    x = np.random.default_rng(0).standard_normal((2000, 2))
    np.savetxt(
        path, np.column_stack([np.arange(2000) / 100.0, x]), delimiter=",", header="t,g1,g2", comments=""
    )
    for command in ("analyze", "fuse"):
        assert main([command, str(path), "--temp-compensate"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and "no temperature column" in err and err.count("\n") == 1


def test_fuse_temp_compensate_says_what_it_removed(tmp_path, capsys):
    effects = SensorEffects(thermal_deg_h_per_degc=40.0, temp_swing_degc=5.0, temp_cycle_s=1200.0)
    path = _write(tmp_path / "short_thermal.csv", effects, GyroNoise(N=0.5), 36_000, 5)  # 1 h
    assert main(["fuse", str(path), "--temp-compensate", "--json"]) == 0
    captured = capsys.readouterr()
    assert "--temp-compensate: the thermal model" in captured.err and "gyro1, gyro2" in captured.err
    assert json.loads(captured.out)
