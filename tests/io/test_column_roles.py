"""Column roles by the naming conventions of common IMU logs, and as the user says."""

from __future__ import annotations

import pytest

from vgyro_gui.io.column_roles import assign_roles, aux_unit, rate_unit, split_name


def roles(header: str, **kwargs):
    names = [cell.strip().strip('"') for cell in header.split(",")]
    found = assign_roles(names, **kwargs)
    pick = lambda indices: [names[i] for i in indices]  # noqa: E731
    return found, pick


def test_vgyro_files_keep_their_roles():
    r, pick = roles("t,host_t,seq,gyro1,gyro2,acc_x,temp_1")
    assert (r.time, r.host_time, r.seq) == (0, 1, 2)
    assert pick(r.gyros) == ["gyro1", "gyro2"] and pick(r.aux) == ["acc_x", "temp_1"]
    assert r.time_unit is None and r.rate_units is None and r.notes == []


def test_asl_euroc_header_declares_ns_and_rad_per_s():
    r, pick = roles(
        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
        "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
    )
    assert r.time == 0 and r.time_unit == "ns" and r.rate_units == "rad/s"
    assert pick(r.gyros) == [f"w_RS_S_{a} [rad s^-1]" for a in "xyz"]
    assert len(r.aux) == 3


def test_phyphox_leaves_the_magnitude_out():
    r, pick = roles(
        '"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z (rad/s)","Absolute (rad/s)"'
    )
    assert r.time == 0 and r.time_unit == "s" and r.rate_units == "rad/s"
    assert len(r.gyros) == 3 and pick(r.ignored) == ["Absolute (rad/s)"]
    assert "a magnitude" in r.notes[0]


def test_px4_sensor_combined():
    r, pick = roles(
        "timestamp,gyro_rad[0],gyro_rad[1],gyro_rad[2],gyro_integral_dt,accelerometer_timestamp_relative,"
        "accelerometer_m_s2[0],accelerometer_m_s2[1],accelerometer_m_s2[2],accelerometer_clipping"
    )
    assert r.time == 0 and r.time_unit is None  # PX4 does not say: microseconds, given by --time-unit
    assert pick(r.gyros) == ["gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]"] and r.rate_units == "rad/s"
    assert pick(r.aux) == [f"accelerometer_m_s2[{i}]" for i in range(3)]
    assert pick(r.ignored) == [
        "gyro_integral_dt",
        "accelerometer_timestamp_relative",
        "accelerometer_clipping",
    ]


def test_a_counter_and_a_second_time_column():
    r, pick = roles("PacketCounter,SampleTimeFine,Gyr_X,Gyr_Y,Gyr_Z,Acc_X")
    assert r.seq == 0 and r.time is None and pick(r.gyros) == ["Gyr_X", "Gyr_Y", "Gyr_Z"]
    assert pick(r.ignored) == ["SampleTimeFine"] and "--time-column" in r.notes[0]
    r, pick = roles("time,seconds_elapsed,z,y,x")
    assert r.time == 0 and pick(r.gyros) == ["z", "y", "x"] and pick(r.ignored) == ["seconds_elapsed"]


def test_mixed_units_declare_none():
    r, _ = roles("t,gx_dps,gy_rad")
    assert r.rate_units is None and len(r.gyros) == 2


def test_what_the_user_says_wins():
    r, pick = roles("PacketCounter,SampleTimeFine,Gyr_X,Gyr_Y,Gyr_Z", time_column="SampleTimeFine")
    assert r.time == 1 and len(r.gyros) == 3 and r.ignored == []
    r, pick = roles("t,a,b,c,norm", gyro_columns=["c", "a"])
    assert pick(r.gyros) == ["c", "a"] and pick(r.ignored) == ["b", "norm"]
    r, pick = roles("time,x,y", time_column="none")  # no time read; a time column is still no gyro
    assert r.time is None and pick(r.gyros) == ["x", "y"] and pick(r.ignored) == ["time"]
    with pytest.raises(KeyError, match="no column 'w' for --gyro-columns .*the columns are t, x"):
        roles("t,x", gyro_columns=["w"])


@pytest.mark.parametrize(
    ("name", "base", "unit"),
    [
        ("w_RS_S_x [rad s^-1]", "w_rs_s_x", "rad s^-1"),
        ("gyro_rad[2]", "gyro", "rad"),
        ("Time (s)", "time", "s"),
        ("#timestamp [ns]", "timestamp", "ns"),
        ("time_us", "time", "us"),
        ("gyro1", "gyro1", None),
    ],
)
def test_names_split_into_base_and_unit(name, base, unit):
    column = split_name(name)
    assert (column.base, column.unit) == (base, unit)


@pytest.mark.parametrize(
    ("unit", "expected"),
    [("rad s^-1", "rad/s"), ("deg/sec", "deg/s"), ("dps", "deg/s"), ("°/h", "deg/h"), ("m s^-2", None)],
)
def test_rate_units_are_read(unit, expected):
    assert rate_unit(unit) == expected


def test_auxiliary_channels_by_name():
    names = ("acc_x", "Temp_board", "MagZ", "a_RS_S_y [m s^-2]", "gyro_x", "a_rate")
    assert [aux_unit(n) for n in names] == ["m/s^2", "degC", "uT", "m/s^2", None, None]
