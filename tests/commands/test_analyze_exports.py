"""`vgyro analyze` exports (--kalibr, --csv, --allan-csv), --deviation, and ROS bags end to end."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import yaml
from bags import simulated_imu, write_ros2_bag

from vgyro_gui.cli import main
from vgyro_gui.commands.analyze import DEVIATION_CHOICES
from vgyro_gui.core.allan.deviations import DEVIATIONS, deviation
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.io.kalibr import KALIBR_KEYS
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

RATE = 100.0
SAMPLES = 40_000
# accelerometer axes simulated as a gyro in "deg/s" would be, in m/s^2: N 0.12 m/s/h^0.5 is a noise
# density of 2e-3 m/s^2/sqrt(Hz), K 64.8 m/s/h^1.5 a random walk of 3e-4 m/s^3/sqrt(Hz)
ACCEL = GyroNoise(N=0.12, K=64.8)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A simulated 3-gyro recording with three accelerometer columns (m/s^2, gravity on z)."""
    gyros = simulate_array(PAPER_PRESET, SAMPLES, RATE, seed=1)
    accel = simulate_array((ACCEL,) * 3, SAMPLES, RATE, seed=2) + [0.0, 0.0, 9.81]
    path = tmp_path_factory.mktemp("rec") / "rec.csv"
    names = ("gyro1", "gyro2", "gyro3", "acc_x", "acc_y", "acc_z")
    write_recording(path, np.arange(SAMPLES) / RATE, np.hstack([gyros, accel]), names=names)
    return path


def analyze(capsys, *args) -> tuple[int, str, str]:
    code = main(["analyze", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_kalibr_file_from_a_recording_with_accelerometer_columns(tmp_path, capsys, recording):
    imu = tmp_path / "imu.yaml"
    code, out, err = analyze(capsys, recording, "--kalibr", imu, "--json")
    assert code == 0 and f"note: wrote {imu}" in err
    data = yaml.safe_load(imu.read_text())  # as Kalibr's ImuParameters reads it
    assert list(data) == list(KALIBR_KEYS)
    assert data["rostopic"] == "/imu0" and data["update_rate"] == 100.0
    for key in KALIBR_KEYS[:4]:
        assert isinstance(data[key], float) and data[key] > 0
    doc = json.loads(out)
    n_max = max(g["coefficients"]["angle_random_walk"]["value"] for g in doc["gyros"])
    assert data["gyroscope_noise_density"] == pytest.approx(math.radians(n_max) / 60, rel=1e-9)
    assert data["gyroscope_noise_density"] == pytest.approx(
        math.radians(max(g.N for g in PAPER_PRESET)) / 60, rel=0.1
    )
    assert data["accelerometer_noise_density"] == pytest.approx(2e-3, rel=0.1)  # the simulated density
    assert 1e-4 < data["accelerometer_random_walk"] < 1e-3  # 3e-4 simulated; K is loose on 400 s
    assert "acc_" in imu.read_text() and "gyro" in imu.read_text()


def test_kalibr_without_accelerometer_refuses_in_one_line_or_takes_the_options(tmp_path, capsys):
    path = tmp_path / "g.csv"
    write_recording(path, np.arange(5000) / RATE, simulate_array(PAPER_PRESET[:1], 5000, RATE, seed=3))
    imu = tmp_path / "imu.yaml"
    code, out, err = analyze(capsys, path, "--kalibr", imu)
    assert code == 2 and not out and len(err.strip().splitlines()) == 1
    assert err.startswith(
        f"error: {imu}: Kalibr needs accelerometer_noise_density and accelerometer_random_walk"
    )
    assert "--accel-noise-density X --accel-random-walk Y" in err and not imu.exists()
    code, out, err = analyze(capsys, path, "--kalibr", imu, "--accel-noise-density", "2e-3",
                             "--accel-random-walk", "3e-4", "--gyro", "gyro1")  # fmt: skip
    data = yaml.safe_load(imu.read_text())
    assert code == 0 and data["accelerometer_noise_density"] == 2e-3
    if "upper bound" in imu.read_text():  # 50 s cannot identify K: the output says so
        assert "warning: " in err and "2-sigma upper bound" in err
    code, _, err = analyze(capsys, path, "--kalibr", imu, "--gyro", "nope", "--accel-noise-density", "1",
                           "--accel-random-walk", "1", "--force")  # fmt: skip
    assert code == 2 and "no gyro named 'nope'" in err


def test_csv_allan_csv_and_deviation(tmp_path, capsys, recording):
    coeffs, curve = tmp_path / "c.csv", tmp_path / "curve.csv"
    code, out, err = analyze(capsys, recording, "--csv", coeffs, "--allan-csv", curve, "--deviation", "hdev")
    assert code == 0 and "Hadamard deviation (overlapping) (octave taus):" in out and "hdev [deg/s]" in out
    rows = list(csv.DictReader(line for line in coeffs.open() if not line.startswith("#")))
    assert [r["gyro"] for r in rows[::5]] == ["gyro1", "gyro2", "gyro3", "acc_x", "acc_y", "acc_z"]
    assert rows[0]["method"] == "joint fit" and rows[15]["term"] == "quantization"
    assert [r["unit"] for r in rows[15:20]] == ["m/s", "m/s/h^0.5", "mg", "m/s/h^1.5", "m/s/h^2"]
    assert rows[16]["term"] == "velocity_random_walk" and float(rows[16]["value"]) == pytest.approx(
        0.12, rel=0.1
    )
    curves = list(csv.DictReader(line for line in curve.open() if not line.startswith("#")))
    assert {r["deviation"] for r in curves} == set(DEVIATIONS) == set(DEVIATION_CHOICES)
    assert "# accelerometers (acc_x, acc_y, acc_z): value/lo/hi in m/s^2" in curve.read_text()
    acc = [r for r in curves if r["gyro"] == "acc_z" and r["deviation"] == "adev"]
    z = load_recording(recording).aux["acc_z"]
    np.testing.assert_allclose([float(r["value"]) for r in acc], deviation(z, RATE, "adev").adev, rtol=1e-9)
    mdev = [r for r in curves if r["gyro"] == "gyro2" and r["deviation"] == "mdev"]
    data = load_recording(recording).gyro("gyro2")
    expected = deviation(data, RATE, "mdev")
    np.testing.assert_allclose([float(r["value"]) for r in mdev], expected.adev, rtol=1e-9)
    np.testing.assert_allclose([float(r["hi"]) for r in mdev], expected.hi, rtol=1e-9)
    assert [int(r["n"]) for r in mdev] == expected.n.tolist()
    code, out, _ = analyze(capsys, recording, "--deviation", "totdev", "--json")
    gyro = json.loads(out)["gyros"][0]
    assert gyro["deviation"]["kind"] == "totdev" and len(gyro["deviation"]["lo"]) == len(
        gyro["deviation"]["tau_s"]
    )
    assert "allan" in gyro  # the existing keys stay


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_bag_and_mcap_file_end_to_end(tmp_path, capsys, storage):
    imu = simulated_imu(3000, 200.0, seed=8)
    bag = write_ros2_bag(tmp_path / "bag", {"/imu/data": imu, "/imu/other": imu}, storage=storage)
    target = next(bag.glob("*.mcap")) if storage == "mcap" else bag
    yaml_path = tmp_path / "imu.yaml"
    code, out, err = analyze(capsys, target, "--topic", "/imu/data", "--json", "--kalibr", yaml_path)
    assert code == 0
    doc = json.loads(out)
    assert [g["name"] for g in doc["gyros"]] == ["gyro_x", "gyro_y", "gyro_z"] and doc["samples"] == 3000
    assert doc["rate_hz"] == pytest.approx(200.0)
    # white noise of 1e-3 rad/s at 200 Hz: N = 1e-3 / sqrt(200) rad/s/sqrt(Hz)
    data = yaml.safe_load(yaml_path.read_text())
    assert data["rostopic"] == "/imu/data" and data["update_rate"] == 200.0
    assert data["gyroscope_noise_density"] == pytest.approx(1e-3 / math.sqrt(200.0), rel=0.15)
    assert data["accelerometer_noise_density"] == pytest.approx(0.02 / math.sqrt(200.0), rel=0.15)
    code, out, _ = analyze(capsys, target, "--json")  # both topics, aligned
    assert code == 0 and len(json.loads(out)["gyros"]) == 6


def test_bag_errors_are_one_line(tmp_path, capsys):
    bag = write_ros2_bag(tmp_path / "bag", {"/imu": simulated_imu(500, 100.0)})
    code, _, err = analyze(capsys, bag, "--topic", "/cam")
    assert code == 2 and err.startswith(f"error: {bag}: topic /cam is not in the bag")
    junk = tmp_path / "x.mcap"
    junk.write_bytes(b"not an mcap file at all")
    code, _, err = analyze(capsys, junk)
    assert code == 2 and err.startswith(f"error: {junk}: not a readable ROS bag")
    code, _, err = analyze(capsys, bag, "--units", "deg/s")
    assert code == 2 and "do not apply" in err
