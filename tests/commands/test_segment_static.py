"""Motion on every analysis, ``--segment static``, and one sensor recorded twice, on the real MIMU4444 board
(eight MPU-9150 turned between 20 static orientations, ../shared/realdata/mimu4444, MIT licence) and on
simulated data."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mimu4444 import MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.cli import main
from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.duplicates import check_distinct, same_sensor_pairs
from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.core.motion import find_motion
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.sources import open_recording


def _write(path, values, names, rate_hz):
    t = np.arange(len(values)) / rate_hz
    np.savetxt(
        path,
        np.column_stack([t, values]),
        delimiter=",",
        header="t," + ",".join(names),
        comments="",
        fmt="%.9g",
    )
    return str(path)


@pytest.fixture(scope="module")
def board():
    """The z rate of each of the eight IMUs, deg/s."""
    if not MIMU_DIR.is_dir():
        pytest.skip(f"real data not found at {MIMU_DIR}")
    return gyro_counts()[:, :, 2] / 16.4


def test_static_n_is_the_n_of_the_static_stretches_and_motion_is_listed(board, tmp_path, capsys):
    path = _write(tmp_path / "mimu.csv", board[:, [0]], ["imu1_z"], RATE_HZ)
    assert main(["analyze", path, "--segment", "static", "--json"]) == 0
    out = capsys.readouterr()
    result = json.loads(out.out)
    quality = result["data_quality"]
    assert quality["segment"] == "static" and len(quality["motion"]) >= 20
    assert all(m["peak_deg_s"] > 10.0 and m["t_end_s"] > m["t_start_s"] for m in quality["motion"])
    moving = find_motion(board[:, [0]], RATE_HZ).moving()
    assert quality["samples_used"] == int(np.count_nonzero(~moving))
    assert "motion: " in out.err and "--segment static: analysing the" in out.err
    # the Allan deviation of the static stretches the data set lists (trimmed, each mean removed, NaN between)
    ref = np.full(len(board), np.nan)
    for first, last in static_segments():
        ref[first : last + 1] = board[first : last + 1, 0] - board[first : last + 1, 0].mean()
    allan = allan_deviation(ref, RATE_HZ, confidence=False)
    curve = result["gyros"][0]["allan"]
    short = np.asarray(curve["tau_s"]) <= 4.0  # where both curves rest on thousands of terms
    np.testing.assert_allclose(np.asarray(curve["adev"])[short], allan.adev[: int(short.sum())], rtol=0.1)
    assert main(["analyze", path, "--json"]) == 0  # all of it: the turns taken for noise
    whole = json.loads(capsys.readouterr().out)
    assert whole["data_quality"]["motion"] == quality["motion"]
    at_1s = curve["tau_s"].index(1.024)
    assert whole["gyros"][0]["allan"]["adev"][at_1s] > 10 * curve["adev"][at_1s]


def test_a_static_record_has_no_motion_and_static_keeps_every_sample(tmp_path, capsys):
    rates = simulate_array(PAPER_PRESET, 6000, 100.0, seed=11)
    path = _write(tmp_path / "sim.csv", rates, ["g1", "g2", "g3"], 100.0)
    assert main(["analyze", path, "--segment", "static", "--json"]) == 0
    quality = json.loads(capsys.readouterr().out)["data_quality"]
    assert quality["motion"] == [] and quality["samples_used"] == 6000


def test_the_boards_distinct_imus_are_accepted_at_rest_though_they_correlate_in_the_turns(board, tmp_path):
    motion = find_motion(board, RATE_HZ)
    assert same_sensor_pairs(board, ~motion.moving()) == []
    assert same_sensor_pairs(board)  # every sample: the turns make them look alike
    path = _write(tmp_path / "mimu.csv", board, [f"imu{i + 1}_z" for i in range(8)], RATE_HZ)
    given = fusion_input(open_recording(path))
    assert np.count_nonzero(~given.at_rest) == np.count_nonzero(motion.moving())
    check_distinct(given.data, given.names, given.at_rest)  # fuse_input's check: not refused


def test_one_sensor_recorded_twice_is_refused_naming_every_pair(board, tmp_path, capsys):
    t = np.arange(len(board)) / RATE_HZ
    compensated = board[:, 0] - 0.01 * t / t[-1]  # the same samples less a slowly estimated bias
    copy = board[:, 2].copy()
    copy[::250] += 0.061  # 0.4 % of the samples differ by one step
    values = np.column_stack([board[:, 0], compensated, board[:, 2], copy, board[:, 4]])
    path = _write(tmp_path / "twice.csv", values, ["meas_y", "out_y", "meas_z", "out_z", "other"], RATE_HZ)
    assert main(["fuse", path]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) >= 1 and "Traceback" not in "\n".join(err)
    line = err[-1]
    assert line.startswith(f"error: {path}: meas_y and out_y (") and "meas_z and out_z (" in line
    assert "look like the same sensor recorded twice" in line and "other" not in line.split("look like")[0]


def test_fusion_input_of_the_static_stretches_has_the_motion_as_gap_rows(board, tmp_path):
    path = _write(tmp_path / "mimu.csv", board[:, [0, 2]], ["imu1_z", "imu3_z"], RATE_HZ)
    given = fusion_input(open_recording(path), segment="static")
    motion = find_motion(board[:, [0, 2]], RATE_HZ)
    assert np.array_equal(np.isnan(given.data).all(axis=1), motion.moving())
    assert given.quality.samples_used == len(board) - motion.moving_rows and not given.at_rest.all()
    for a, b in motion.static_stretches():  # each rest without its own mean
        np.testing.assert_allclose(given.data[a:b].mean(axis=0), 0.0, atol=1e-9)


def test_distinct_coarsely_quantized_sensors_are_not_copies_and_a_near_copy_is():
    rng = np.random.default_rng(1)
    a, b = (np.round(rng.normal(0.0, 0.2, 50_000)) for _ in range(2))  # mostly at 0: half the changes match
    assert same_sensor_pairs(np.column_stack([a, b])) == []
    c = np.round(rng.normal(0.0, 3.0, 50_000))  # noise of a few quanta
    near = c + 0.05 * np.arange(c.size) / c.size  # a copy less a slow bias: no sample equal
    near[::300] = np.round(near[::300] + 1.0)
    (pair,) = same_sensor_pairs(np.column_stack([c, near]))
    assert pair.diff_correlation > 0.95 and pair.equal_fraction < 0.01
