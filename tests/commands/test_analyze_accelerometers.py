"""`vgyro analyze` on accelerometers: the table, --json `accelerometers`, --channels, --kalibr from the
measured accelerometer terms, --vins (real IMUs: tests/core/test_channel_kinds_real.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from vgyro_gui.cli import main
from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.io.vins import VINS_KEYS
from vgyro_gui.io.writer import write_recording

RATE = 100.0
SAMPLES = 30_000
# accelerometer axes simulated as a gyro in "deg/s" would be, in m/s^2: N in m/s/h^0.5, K in m/s/h^1.5
ACCEL = (GyroNoise(N=0.12, K=64.8), GyroNoise(N=0.2, K=30.0), GyroNoise(N=0.1, K=40.0))
ACC = ("acc_x", "acc_y", "acc_z")


def analyze(capsys, *args) -> tuple[int, str, str]:
    code = main(["analyze", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """Three gyros and three accelerometer axes in g (gravity on z), converted by the loader."""
    gyros = simulate_array(PAPER_PRESET, SAMPLES, RATE, seed=5)
    accel = (simulate_array(ACCEL, SAMPLES, RATE, seed=6) + [0.0, 0.0, 9.80665]) / 9.80665
    path = tmp_path_factory.mktemp("imu") / "imu.csv"
    names = ("gyro1", "gyro2", "gyro3", *(f"{n} [g]" for n in ACC))
    write_recording(path, np.arange(SAMPLES) / RATE, np.hstack([gyros, accel]), names=names)
    return path


def test_json_table_and_channels(capsys, recording):
    code, out, err = analyze(capsys, recording, "--json")
    assert code == 0 and "converted from g to m/s^2" in err and "gravity on the axis" in err
    doc = json.loads(out)
    assert [g["name"] for g in doc["gyros"]] == ["gyro1", "gyro2", "gyro3"]
    assert [a["name"] for a in doc["accelerometers"]] == list(ACC)
    for a, simulated in zip(doc["accelerometers"], ACCEL):
        assert set(a) >= {"name", "allan", "coefficients", "joint_fit", "notes"} and a["unit"] == "m/s^2"
        assert set(a["allan"]) == {"tau_s", "adev", "lo", "hi", "n"}
        vrw = a["coefficients"]["velocity_random_walk"]
        assert vrw["unit"] == "m/s/h^0.5" and vrw["value"] == pytest.approx(simulated.N, rel=0.05)
        units = [a["coefficients"][t]["unit"] for t in ACCELEROMETER.terms]
        assert units == list(ACCELEROMETER.units)
        assert set(a["coefficients"][ACCELEROMETER.terms[0]]) == {"value", "sigma", "upper_bound", "unit"}
        # the m/s^2 white noise at tau = 1 s is N / 60: the curve read in m/s^2, not in g
        one = a["allan"]["tau_s"].index(0.64)
        assert a["allan"]["adev"][one] == pytest.approx(simulated.N / 60 / 0.8, rel=0.1)
        assert a["joint_fit"]["p_value"] is not None and "angle_random_walk" not in a["coefficients"]
    code, out, _ = analyze(capsys, recording)
    gyro_table, acc_table = out.split("accelerometers: ")
    assert "== gyro3: noise coefficients" in gyro_table and "== acc_x" not in gyro_table
    assert "== acc_z (accelerometer): noise coefficients" in acc_table and "adev [m/s^2]" in acc_table
    assert "velocity_random_walk     N" in acc_table and "mg" in acc_table
    code, out, _ = analyze(capsys, recording, "--channels", "acc", "--json", "--deviation", "mdev")
    doc = json.loads(out)
    assert doc["gyros"] == [] and len(doc["accelerometers"]) == 3 and doc["samples"] == SAMPLES
    mdev = doc["accelerometers"][0]["deviation"]
    assert mdev["kind"] == "mdev" and mdev["value"][0] == pytest.approx(
        doc["accelerometers"][0]["allan"]["adev"][0]
    )
    code, out, _ = analyze(capsys, recording, "--deviation", "hdev")
    assert "hdev [m/s^2]" in out.split("accelerometers: ")[1] and "hdev [deg/s]" in out
    code, out, _ = analyze(capsys, recording, "--channels", "gyro", "--json")
    assert (
        json.loads(out)["accelerometers"] == []
        and "accelerometers" not in analyze(capsys, recording, "--channels", "gyro")[1]
    )


def test_kalibr_and_vins_take_the_measured_accelerometer_terms(tmp_path, capsys, recording):
    imu, vins = tmp_path / "imu.yaml", tmp_path / "vins.yaml"
    code, out, err = analyze(capsys, recording, "--json", "--kalibr", imu, "--vins", vins)
    assert code == 0 and f"note: wrote {imu}" in err and f"note: wrote {vins}" in err
    doc = json.loads(out)
    kalibr = yaml.safe_load(imu.read_text())  # as Kalibr's ImuParameters reads it
    vrw = [a["coefficients"]["velocity_random_walk"]["value"] for a in doc["accelerometers"]]
    assert kalibr["accelerometer_noise_density"] == pytest.approx(max(vrw) / 60, rel=1e-9)
    assert max(vrw) == pytest.approx(max(a.N for a in ACCEL), rel=0.05)
    arw = [a["coefficients"]["acceleration_random_walk"] for a in doc["accelerometers"]]
    k = max(c["value"] for c in arw if c["value"] is not None)
    assert kalibr["accelerometer_random_walk"] == pytest.approx(k / 3600**1.5, rel=1e-9)
    assert kalibr["accelerometer_random_walk"] == pytest.approx(64.8 / 3600**1.5, rel=0.5)  # K on 300 s
    text = imu.read_text()
    assert "velocity_random_walk N = " in text and "of accelerometer acc_" in text
    lines = vins.read_text().splitlines()
    assert lines[0] == "%YAML:1.0"  # cv::FileStorage's directive; the rest is plain YAML
    values = yaml.safe_load("\n".join(lines[1:]))
    assert list(values) == list(VINS_KEYS)
    for key, kalibr_key in VINS_KEYS.items():
        assert isinstance(values[key], float) and values[key] == kalibr[kalibr_key]
    # given values still win; --channels acc cannot make a file that needs the gyros
    code, _, _ = analyze(capsys, recording, "--vins", vins, "--accel-noise-density", "1e-3",
                         "--accel-random-walk", "2e-4", "--force")  # fmt: skip
    assert code == 0 and yaml.safe_load(vins.read_text().split("\n", 1)[1])["acc_n"] == 1e-3
    code, _, err = analyze(capsys, recording, "--channels", "acc", "--kalibr", imu, "--force")
    assert code == 2 and err.startswith(f"error: {imu}: Kalibr and VINS-Fusion need the gyros")


def test_a_gyro_only_file_refuses_channels_acc_in_one_line(tmp_path, capsys):
    path = tmp_path / "g.csv"
    write_recording(path, np.arange(2000) / RATE, simulate_array(PAPER_PRESET, 2000, RATE, seed=1))
    code, out, err = analyze(capsys, path, "--channels", "acc")
    assert (
        code == 2
        and out == ""
        and err == f"error: {path}: --channels acc: the recording has no accelerometer (acc*) columns\n"
    )
    code, out, _ = analyze(capsys, path, "--json")
    assert code == 0 and json.loads(out)["accelerometers"] == []


def test_a_dead_accelerometer_axis_does_not_cost_the_gyros(tmp_path, capsys):
    n = 3000
    data = np.hstack([simulate_array(PAPER_PRESET, n, RATE, seed=2), np.zeros((n, 1))])
    path = tmp_path / "dead.csv"
    write_recording(path, np.arange(n) / RATE, data, names=("g1", "g2", "g3", "acc_x"))
    code, out, err = analyze(capsys, path, "--json")
    doc = json.loads(out)
    assert code == 0 and len(doc["gyros"]) == 3 and doc["accelerometers"] == []
    assert "note: the accelerometers are not analysed: " in err and "acc_x" in doc["accelerometer_notes"][0]
    code, out, err = analyze(capsys, path, "--channels", "acc")
    assert code == 2 and out == "" and err.startswith("error: ") and "constant" in err
    assert len(err.splitlines()) == 1
