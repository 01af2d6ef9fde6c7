"""Loader: auxiliary channels (acc*, temp*, mag*) and the one sidecar name with its marker key."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import SIDECAR_MARKER, aux_unit, load_recording, sidecar_path
from vgyro_gui.io.writer import write_recording

ROWS = (
    "t,gyro_x,acc_x,Temp_board,gyro_y,MagZ\n"
    "0,1,9.8,25.0,2,40\n0.01,1.5,9.81,25.1,2.5,41\n0.02,2,9.79,25.2,3,42\n"
)


def test_aux_columns_are_kept_and_never_gyros(tmp_path):
    path = tmp_path / "imu.csv"
    path.write_text("# units: rad/s\n" + ROWS)
    recording = load_recording(path)
    assert recording.names == ("gyro_x", "gyro_y")
    np.testing.assert_allclose(recording.gyro("gyro_x"), np.degrees([1, 1.5, 2]))  # units apply to gyros
    assert list(recording.aux) == ["acc_x", "Temp_board", "MagZ"]
    np.testing.assert_array_equal(recording.aux["acc_x"], [9.8, 9.81, 9.79])  # as read, m/s^2
    np.testing.assert_array_equal(recording.aux["MagZ"], [40, 41, 42])
    assert not recording.aux["acc_x"].flags.writeable
    assert [aux_unit(n) for n in ("acc_x", "Temp_board", "MagZ", "gyro_x")] == ["m/s^2", "degC", "uT", None]


def test_aux_follows_angle_differencing_and_segments(tmp_path):
    path = tmp_path / "a.csv"
    rows = "0,0,1\n0.01,0.01,2\n0.02,0.02,3\n1.00,1.0,4\n1.01,1.01,5\n"
    path.write_text("# data: angle\nt,angle,acc_z\n" + rows)
    recording = load_recording(path)
    assert recording.samples == 3 and recording.gaps  # the interval across the gap is dropped
    np.testing.assert_array_equal(recording.aux["acc_z"], [2, 3, 5])
    segment = recording.longest_segment()
    np.testing.assert_array_equal(segment.aux["acc_z"], [2, 3])


def test_a_file_of_aux_columns_only_is_refused(tmp_path):
    path = tmp_path / "acc.csv"
    path.write_text("t,acc_x,acc_y\n0,1,2\n0.01,1,2\n")
    with pytest.raises(DataError, match=r"acc\.csv: no gyro column \(the columns acc_x, acc_y are"):
        load_recording(path)


def test_file_json_without_the_marker_is_never_a_sidecar(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_text("gyro1\n1\n2\n3\n")
    analysis = tmp_path / "rec.json"  # e.g. vgyro analyze rec.csv --json > rec.json
    analysis.write_text(json.dumps({"rate_hz": 20.0, "units": "rad/s", "gyros": []}))
    recording = load_recording(path)
    assert recording.rate_hz == 100.0 and recording.units == "deg/s"
    assert not any("sidecar" in w or "rec.json" in w for w in recording.warnings)
    analysis.write_text('{"rate_hz": 20.0, "gyr')  # being written: still silent
    assert not any("rec.json" in w for w in load_recording(path).warnings)


def test_file_json_with_the_marker_is_read(tmp_path):
    path = tmp_path / "old.csv"
    path.write_text("gyro1\n1\n2\n3\n")
    (tmp_path / "old.json").write_text(json.dumps({SIDECAR_MARKER: 1, "rate_hz": 20.0}))
    assert load_recording(path).rate_hz == 20.0
    sidecar_path(path).write_text(json.dumps({"rate_hz": 50.0}))  # FILE.csv.json comes first
    assert load_recording(path).rate_hz == 50.0


def test_the_writer_and_the_recorder_write_the_marker(tmp_path):
    from vgyro_gui.acquisition.recorder import Recorder

    written = write_recording(tmp_path / "w.csv", np.arange(3) / 10.0, np.zeros((3, 1)), sidecar={"a": 1})
    assert json.loads(sidecar_path(written).read_text())[SIDECAR_MARKER] == 1
    recorder = Recorder(tmp_path / "r.csv", 1, 100.0, "ascii", {})
    recorder.close()
    assert json.loads(sidecar_path(tmp_path / "r.csv").read_text())[SIDECAR_MARKER] == 1
