"""Channel names are checked where they enter (a frame description, an .npz, the recorder): a comma, a
line break or two names differing only in case are refused in one line; a unit written into a name is
the field's unit, converted once as the frame is read, and the recording reads back in it."""

from __future__ import annotations

import io

import numpy as np
import pytest

from vgyro_gui.acquisition.frame_spec import parse_frame_spec
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import SpecFormat, make_parser
from vgyro_gui.acquisition.recorder import Recorder
from vgyro_gui.acquisition.ring_buffer import FrameBlock
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.readers import read_npz


def spec(*fields: dict):
    return parse_frame_spec({"kind": "ascii", "fields": [{"name": "n", "role": "seq"}, *fields]}, "dev.toml")


@pytest.mark.parametrize(
    ("names", "message"),
    [
        (("a,b", "c"), "'a,b': a channel name must not hold a comma"),
        (("a\nb", "c"), "a channel name must not hold a line break"),
        (("Yaw", "yaw"), "'yaw' names two fields (names are compared ignoring case)"),
        (('say "x"', "c"), "must not hold a quote"),
    ],
)
def test_names_that_would_break_the_recording_are_refused_in_one_line(names, message):
    with pytest.raises(DataError) as error:
        spec(*({"name": name, "role": "gyro"} for name in names))
    text = str(error.value)
    assert text.startswith("dev.toml: fields[") and message in text and "\n" not in text


def test_a_unit_in_a_name_is_the_fields_unit_converted_once(tmp_path):
    fmt = SpecFormat(
        spec(
            {"name": "yaw [rad/s]", "role": "gyro"},
            {"name": "acc_x [g]", "role": "acc"},
            {"name": "gx_dps", "role": "gyro"},
        )
    )
    assert fmt.gyro_names == ("yaw", "gx") and fmt.aux_names == ("acc_x",)
    (frame,) = make_parser(fmt).feed(b"7,1.0,2.0,3.0\n")
    assert frame.rates == pytest.approx((np.degrees(1.0), 3.0)) and frame.aux == pytest.approx((2 * 9.80665,))
    path = tmp_path / "units.csv"
    with Recorder(
        path, 2, 100.0, "ascii", PortSettings(), gyro_names=fmt.gyro_names, aux_names=fmt.aux_names
    ) as rec:
        for k in range(20):
            rec.submit(
                FrameBlock(
                    np.array([k / 100.0]),
                    np.array([k]),
                    np.array([frame.rates]),
                    None,
                    None,
                    np.array([frame.aux]),
                )
            )
    recording = load_recording(path)
    assert recording.names == ("yaw", "gx")
    np.testing.assert_allclose(recording.gyros[0], [np.degrees(1.0), 3.0])
    np.testing.assert_allclose(recording.aux["acc_x"], 2 * 9.80665)  # m/s^2, not converted again


def test_a_unit_in_a_name_that_the_units_key_contradicts_is_refused():
    with pytest.raises(DataError, match=r"fields\[2\].units: 'm/s\^2', but the name 'acc_x \[g\]' says 'g'"):
        spec({"name": "g1", "role": "gyro"}, {"name": "acc_x [g]", "role": "acc", "units": "m/s^2"})
    with pytest.raises(DataError, match="declares the unit 'furlongs'"):
        spec({"name": "g1 [furlongs]", "role": "gyro"})


def test_the_recorder_refuses_names_that_differ_only_in_case(tmp_path):
    with pytest.raises(DataError, match="repeat"):
        Recorder(tmp_path / "r.csv", 2, 100.0, "ascii", PortSettings(), gyro_names=("Yaw", "yaw"))
    with pytest.raises(DataError, match="comma"):
        Recorder(tmp_path / "r.csv", 1, 100.0, "ascii", PortSettings(), gyro_names=("a,b",))


@pytest.mark.parametrize("bad", ["a,b", "a\nb"])
def test_an_npz_with_a_name_that_would_break_a_csv_is_refused(bad):
    buf = io.BytesIO()
    np.savez(buf, gyros=np.ones((10, 2)), names=np.array([bad, "c"]))
    with pytest.raises(DataError, match="must not hold") as error:
        read_npz(buf.getvalue(), "x.npz")
    assert str(error.value).startswith("x.npz: 'names': gyro") and "\n" not in str(error.value)


@pytest.mark.parametrize(
    ("name", "read_back_as"),
    [("counter", "frame-counter"), ("time", "left out"), ("norm", "magnitude"), ("a_x", "accelerometer")],
)
def test_a_gyro_name_the_recording_would_read_back_as_another_role_is_refused(name, read_back_as):
    with pytest.raises(DataError) as error:
        spec({"name": name, "role": "gyro"})
    text = str(error.value)
    assert text.startswith("dev.toml: fields[1].name") and read_back_as in text and "\n" not in text
