"""Logs written by other tools read as they are: their headers' time and rate units, their counters,
their comment styles, and the columns that are not channels left out with a note.

The headers are those the tools write (ASL/EuRoC and TUM-VI datasets, phyphox, PX4 log CSVs, Xsens MT
Manager exports, the Android Sensor Logger app); the numbers are simulated white noise, so the angle
random walk each file must give is known: N = sigma [deg/s] / sqrt(rate) * 60.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vgyro_gui.commands.data_quality import TIME_UNIT_CHOICES
from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.errors import DataError
from vgyro_gui.io.clock import TIME_UNITS
from vgyro_gui.io.loader import load_recording

SIGMA_RAD_S = 0.004
ROWS = 4000


def white(columns: int, seed: int = 3) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, SIGMA_RAD_S, (ROWS, columns))


def write(path, header: str, rows, preamble: str = "") -> str:
    path.write_text(preamble + header + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return str(path)


def expected_n(rate_hz: float, sigma_deg_s: float) -> float:
    return sigma_deg_s / math.sqrt(rate_hz) * 60.0


def test_an_asl_euroc_imu_csv_reads_ns_stamps_and_rad_per_s(tmp_path):
    w, a = white(3), white(3, seed=4) + [9.81, 0.0, 0.0]
    stamps = 1403636579758555392 + np.arange(ROWS, dtype=np.int64) * 5_000_000  # 200 Hz, ns since 1970
    header = (
        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
        "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
    )
    rows = [[s, *(f"{x:.17g}" for x in (*wi, *ai))] for s, wi, ai in zip(stamps, w, a)]
    recording = load_recording(write(tmp_path / "data.csv", header, rows))
    assert recording.n_gyros == 3 and recording.units == "rad/s"
    assert recording.rate_hz == pytest.approx(200.0, rel=1e-6)
    np.testing.assert_allclose(recording.gyros, np.degrees(w), rtol=1e-12)
    assert recording.names == ("w_RS_S_x", "w_RS_S_y", "w_RS_S_z")  # deg/s now: the unit left the name
    assert sorted(recording.aux) == [f"a_RS_S_{axis}" for axis in "xyz"]
    assert recording.t[0] == 0.0 and "first stamp: 1403636579.758555" in recording.comments[-1]
    analysis = analyze_recording(recording, AnalysisSettings())
    n = analysis.gyros[0].joint.terms["angle_random_walk"].value
    assert n == pytest.approx(expected_n(200.0, math.degrees(SIGMA_RAD_S)), rel=0.05)


def test_phyphox_time_in_s_rates_in_rad_per_s_and_its_magnitude_left_out(tmp_path):
    w = white(3)
    header = '"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z (rad/s)","Absolute (rad/s)"'
    rows = [
        [f"{k * 0.01:.9E}", *(f"{x:.9E}" for x in wi), f"{np.linalg.norm(wi):.9E}"] for k, wi in enumerate(w)
    ]
    recording = load_recording(write(tmp_path / "Raw Data.csv", header, rows))
    assert recording.names == ("Gyroscope x", "Gyroscope y", "Gyroscope z")
    assert recording.units == "rad/s" and recording.rate_hz == pytest.approx(100.0)
    assert any("'Absolute (rad/s)' is left out (a magnitude)" in note for note in recording.warnings)


def test_a_px4_log_is_read_in_microseconds_and_leaves_its_intervals_out(tmp_path):
    w = white(3)
    header = (
        "timestamp,gyro_rad[0],gyro_rad[1],gyro_rad[2],gyro_integral_dt,"
        "accelerometer_timestamp_relative,accelerometer_m_s2[0],accelerometer_m_s2[1],accelerometer_m_s2[2]"
    )
    rows = [[1_000_000 + 4000 * k, *wi, 4000, 0, 0.1, 0.2, -9.8] for k, wi in enumerate(w)]
    path = write(tmp_path / "log_sensor_combined_0.csv", header, rows)
    implied = load_recording(path)  # in s, 0.00025 Hz: no gyro's; in us (alone of ms, us, ns) 250 Hz
    assert implied.rate_hz == pytest.approx(250.0)
    assert any("t read in us, the one unit that gives a gyro's rate" in note for note in implied.warnings)
    recording = load_recording(path, time_unit="us")
    assert recording.rate_hz == pytest.approx(250.0) and recording.units == "rad/s"
    assert recording.names == ("gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]") and len(recording.aux) == 3


def test_an_xsens_export_with_slash_comments_and_a_packet_counter(tmp_path):
    w = white(3)
    preamble = "// General information:\n//  MT Manager version: 2022.0.0\n"
    rows = [["\t".join(map(str, [k, 100 * k, *wi]))] for k, wi in enumerate(w)]
    path = tmp_path / "MT_export.txt"
    path.write_text(
        preamble + "PacketCounter\tSampleTimeFine\tGyr_X\tGyr_Y\tGyr_Z\n" + "\n".join(r[0] for r in rows)
    )
    recording = load_recording(path, rate_hz=100.0, units="rad/s")
    assert recording.names == ("Gyr_X", "Gyr_Y", "Gyr_Z") and recording.seq is not None
    assert recording.comments[1] == "MT Manager version: 2022.0.0"
    np.testing.assert_allclose(recording.gyros, np.degrees(w), rtol=1e-9)
    assert any("'SampleTimeFine' is left out" in note for note in recording.warnings)
    timed = load_recording(path, time_column="SampleTimeFine", time_unit="us", units="rad/s")  # 100 us ticks
    assert timed.rate_hz == pytest.approx(1e4)  # as told: the user's columns win


def test_the_user_names_the_gyro_columns_and_the_time(tmp_path):
    w = white(3)
    rows = [[1690000000000000000 + 10_000_000 * k, 0.01 * k, *wi] for k, wi in enumerate(w)]
    path = write(tmp_path / "Gyroscope.csv", "time,seconds_elapsed,z,y,x", rows)
    recording = load_recording(path, time_unit="ns", units="rad/s")
    assert recording.names == ("z", "y", "x") and recording.rate_hz == pytest.approx(100.0, rel=1e-6)
    picked = load_recording(path, time_column="seconds_elapsed", gyro_columns=["x", "z"])
    assert picked.names == ("x", "z") and picked.rate_hz == pytest.approx(100.0)
    np.testing.assert_array_equal(picked.gyro("x"), w[:, 2])
    with pytest.raises(DataError, match=r"Gyroscope\.csv line 1: no column 'w' for --gyro-columns"):
        load_recording(path, gyro_columns=["w"])


def test_a_header_unit_against_a_units_comment_is_a_warning(tmp_path):
    path = write(
        tmp_path / "u.csv", "t,gx_dps,gy_dps", [[0.01 * k, 0.1, 0.2] for k in range(300)], "# units: rad/s\n"
    )
    recording = load_recording(path)
    assert recording.units == "rad/s"  # the file's own declaration stands
    assert any("the column names say deg/s" in note for note in recording.warnings)


def test_the_cli_time_unit_choices_are_the_loaders():
    assert TIME_UNIT_CHOICES == tuple(TIME_UNITS)


def test_the_cli_takes_the_columns_and_fuses_a_foreign_log(tmp_path, capsys):
    from vgyro_gui.cli import main

    w = white(3)
    rows = [[1690000000000000000 + 10_000_000 * k, 0.01 * k, *wi] for k, wi in enumerate(w)]
    path = write(tmp_path / "Gyroscope.csv", "time,seconds_elapsed,z,y,x", rows)
    assert (
        main(["analyze", path, "--time-unit", "ns", "--units", "rad/s", "--gyro-columns", "x,y", "--json"])
        == 0
    )
    document = json.loads(capsys.readouterr().out)
    assert [g["name"] for g in document["gyros"]] == ["x", "y"] and document["rate_hz"] == pytest.approx(
        100.0
    )
    assert main(["fuse", path, "--time-column", "seconds_elapsed", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["samples"] == ROWS
    with pytest.raises(SystemExit) as usage:  # argparse's own error: one line, exit 2
        main(["analyze", path, "--gyro-columns", "x,,y"])
    assert usage.value.code == 2
    assert "expected column names separated by commas" in capsys.readouterr().err
    assert main(["analyze", path, "--time-column", "clock"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "no column 'clock' for --time-column" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    ("step", "unit"),
    [(4000, "us"), (10_000_000, "ns"), (2000, "us"), (20.0, None), (0.01, None), (1e5, None)],
)
def test_a_time_unit_is_implied_only_when_seconds_are_impossible_and_one_unit_fits(tmp_path, step, unit):
    """4000 (PX4, us: 250 Hz), 1e7 (Android, ns: 100 Hz), 2000 (us: 500 Hz) each fit one unit; a step
    of 20 is 0.05 Hz in s (possible: kept, with the slow-clock note); 1e5 is 10 Hz in us and 10 kHz in
    ns: no telling, so seconds stay and say why. (ms is never implied: seconds are impossible only
    beyond steps of 1000, which in ms are slower than any gyro.)"""
    rows = [[step * k, *wi] for k, wi in enumerate(white(2)[:600])]
    path = write(tmp_path / "clock.csv", "timestamp,a,b", rows)
    if step == 1e5:
        with pytest.raises(DataError, match="if it is in ms, us or ns, give --time-unit"):
            load_recording(path)
        return
    recording = load_recording(path)
    implied = [w for w in recording.warnings if "t read in" in w]
    if unit is None:
        assert not implied and recording.rate_hz == pytest.approx(1.0 / step)
    else:
        assert f"t read in {unit}" in implied[0]
        assert recording.rate_hz == pytest.approx(1.0 / (step * TIME_UNITS[unit]))


def test_a_header_in_another_language_gives_its_time_by_its_unit_and_its_rates_by_theirs(tmp_path):
    w = white(3)
    header = "Zeit [s],Drehrate X [rad/s],Drehrate Y [rad/s],Drehrate Z [rad/s]"
    rows = [[f"{k * 0.01:.2f}", *(f"{x:.17g}" for x in wi)] for k, wi in enumerate(w)]
    recording = load_recording(write(tmp_path / "messung.csv", header, rows))
    assert recording.names == ("Drehrate X", "Drehrate Y", "Drehrate Z")  # the time is no gyro
    assert recording.units == "rad/s" and recording.rate_hz == pytest.approx(100.0)
    np.testing.assert_allclose(recording.gyros, np.degrees(w), rtol=1e-12)


def test_gyro_columns_in_different_units_are_each_read_in_their_own(tmp_path):
    w = white(3)
    header = "t,gx [rad/s],gy [deg/s],gz [deg/h]"
    scaled = w * [1.0, math.degrees(1.0), 3600 * math.degrees(1.0)]  # all the same rates, three units
    rows = [[f"{k * 0.01:.2f}", *(f"{x:.17g}" for x in wi)] for k, wi in enumerate(scaled)]
    recording = load_recording(write(tmp_path / "mixed.csv", header, rows))
    np.testing.assert_allclose(recording.gyros, np.degrees(w), rtol=1e-12)
    assert recording.names == ("gx", "gy", "gz") and recording.units == "deg/s"
    assert any("'gx [rad/s]' in rad/s, 'gy [deg/s]' in deg/s" in note for note in recording.warnings)


def test_a_gyro_column_without_the_unit_the_others_declare_is_refused(tmp_path):
    rows = [[f"{k * 0.01:.2f}", *wi] for k, wi in enumerate(white(3))]
    with pytest.raises(DataError, match=r"mixed.csv line 1: the gyro columns 'gx \[rad/s\]', 'gy \[rad/s\]'"):
        load_recording(write(tmp_path / "mixed.csv", "t,gx [rad/s],gy [rad/s],gz", rows))


def test_a_gyro_column_that_rises_at_every_row_is_said_to_look_like_a_clock(tmp_path):
    rows = [[f"{k * 0.01:.2f}", *wi] for k, wi in enumerate(white(3))]
    recording = load_recording(write(tmp_path / "log.csv", "ts,gx,gy,gz", rows))
    assert any(
        "column 'ts' rises at every row" in note and "--time-column 'ts'" in note
        for note in recording.warnings
    )
    assert not any(
        "rises at every row" in note
        for note in load_recording(write(tmp_path / "b.csv", "t,gx,gy,gz", rows)).warnings
    )


def test_units_given_against_the_header_s_are_used_and_said(tmp_path):
    rows = [[f"{k * 0.01:.2f}", *wi] for k, wi in enumerate(white(2))]
    recording = load_recording(write(tmp_path / "r.csv", "t,gx [rad/s],gy [rad/s]", rows), units="deg/s")
    assert recording.units == "deg/s"
    assert recording.warnings == (
        f"{tmp_path / 'r.csv'}: units deg/s as given, not rad/s as line 1 (column names) says",
    )


def test_accelerometer_columns_in_g_are_converted_and_a_triad_in_g_unsaid_is_warned_of(tmp_path):
    w, a = white(3), white(3, seed=4) * 0.01 + [0.0, 0.0, 1.0]  # at rest, z up, in g
    rows = [[f"{k * 0.01:.2f}", *wi, *ai] for k, (wi, ai) in enumerate(zip(w, a))]
    said = load_recording(write(tmp_path / "g.csv", "t,gx,gy,gz,acc_x [g],acc_y [g],acc_z [g]", rows))
    assert sorted(said.aux) == ["acc_x", "acc_y", "acc_z"]
    np.testing.assert_allclose(said.aux["acc_z"], a[:, 2] * 9.80665, rtol=1e-12)
    assert not any("are they in g?" in note for note in said.warnings)
    unsaid = load_recording(write(tmp_path / "u.csv", "t,gx,gy,gz,acc_x,acc_y,acc_z", rows))
    assert any(
        "the accelerometer averages 1 in m/s^2" in note and "are they in g?" in note
        for note in unsaid.warnings
    )
    with pytest.raises(
        DataError, match=r"unit 'furlong' of column 'acc_x \[furlong\]' is not one of m/s\^2, g, mg"
    ):
        load_recording(write(tmp_path / "f.csv", "t,gx,gy,gz,acc_x [furlong],acc_y,acc_z", rows))


def test_a_wrapping_millisecond_counter_is_refused_in_its_unit_with_the_way_round(tmp_path):
    stamps = (np.arange(ROWS) * 10) % 32768  # a 15-bit ms counter at 100 Hz wraps after 3277 rows
    rows = [[s, *wi] for s, wi in zip(stamps, white(3))]
    with pytest.raises(DataError) as refused:
        load_recording(write(tmp_path / "w.csv", "timestamp_ms,gx,gy,gz", rows))
    message = str(refused.value)
    assert "w.csv line 3279: t = 2 ms is not after t = 32760 ms on line 3278" in message
    assert "--time-column none --rate HZ" in message
