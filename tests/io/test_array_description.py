"""io.array_description: [[imus]] from a standalone TOML/JSON file or a frame description; every
bad entry a one-line DataError naming the file and the key; the shipped MIMU4444 board."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.mimu4444 import MIMU_DIR
from vgyro_gui.acquisition.frame_spec import load_frame_spec, parse_frame_spec
from vgyro_gui.assets import resource_path
from vgyro_gui.errors import DataError
from vgyro_gui.io.array_description import read_array_description

GOOD = """
[[imus]]
name = "top"
gyros = ["a_x", "a_y", "a_z"]
map = "x,y,z"
position_m = [0.01, 0, 0.001]

[[imus]]
name = "bottom"
gyros = ["b_x", "b_y", "b_z"]
accels = ["acc_b_x", "acc_b_y", "acc_b_z"]
map = [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]
"""


def test_a_standalone_toml_and_the_same_json_give_the_same_board(tmp_path):
    toml = tmp_path / "board.toml"
    toml.write_text(GOOD)
    board = read_array_description(toml)
    assert [imu.name for imu in board.imus] == ["top", "bottom"]
    assert board.map_texts() == ("x,y,z", "-y,-x,-z")
    assert np.array_equal(board.imus[0].position_m, [0.01, 0, 0.001]) and board.imus[1].position_m is None
    assert board.imus[1].accels == ("acc_b_x", "acc_b_y", "acc_b_z")
    as_json = tmp_path / "board.json"
    imus = [
        {"name": "top", "gyros": ["a_x", "a_y", "a_z"], "map": "x,y,z"},
        {"name": "bottom", "gyros": ["b_x", "b_y", "b_z"], "map": [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]},
    ]
    as_json.write_text(json.dumps({"imus": imus}))
    again = read_array_description(as_json)
    assert again.map_texts() == board.map_texts() and again.imus[1].gyros == board.imus[1].gyros


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (('map = "x,y,z"', 'map = "x,y"'), "imus[0].map: 'x,y' is not an axis map: expected three"),
        (('map = "x,y,z"', 'map = "x,-y,z"'), "imus[0].map: not a rotation but a mirror (determinant -1)"),
        (("[-1, 0, 0], [0, 0, -1]]", "[-1, 0, 0], [0, 0, -2]]"), "imus[1].map: not a rotation: its rows are"),
        (('name = "bottom"', 'name = "top"'), "imus[1].name: IMU 'top' is listed twice"),
        (('["b_x", "b_y", "b_z"]', '["b_x", "a_y", "b_z"]'), "imus[1].gyros: channel 'a_y' is given twice"),
        (('["b_x", "b_y", "b_z"]', '["b_x", "b_y"]'), "imus[1].gyros: expected three channel names"),
        (("position_m = [0.01, 0, 0.001]", 'position_m = [0, "up", 0]'), "imus[0].position_m: expected"),
        (("position_m = [0.01, 0, 0.001]", "position = [0, 0, 0]"), "imus[0].position: unknown key"),
        (('map = "x,y,z"\n', ""), "imus[0].map: missing"),
    ],
)
def test_a_bad_entry_is_one_line_naming_the_file_and_key(tmp_path, edit, message):
    path = tmp_path / "board.toml"
    path.write_text(GOOD.replace(*edit, 1))
    with pytest.raises(DataError) as info:
        read_array_description(path)
    text = str(info.value)
    assert text.startswith(f"{path}: {message}") and "\n" not in text


def test_a_file_without_imus_or_not_toml_says_so(tmp_path):
    path = tmp_path / "board.toml"
    path.write_text('name = "no imus"\n')
    with pytest.raises(DataError, match=r"board\.toml: imus: missing"):
        read_array_description(path)
    path.write_text("[[imus]\n")
    with pytest.raises(DataError, match=r"(?i)board\.toml: not a valid TOML array description"):
        read_array_description(path)
    path.write_text("imus = 3\n")
    with pytest.raises(DataError, match=r"board\.toml: imus: expected a list of \[\[imus\]\] tables"):
        read_array_description(path)


def test_in_a_frame_description_every_channel_must_be_one_of_its_fields():
    fields = [{"name": f"gyro{i}_{a}", "type": "int16", "role": "gyro"} for i in (1, 2) for a in "xyz"] + [
        {"name": "acc1_x", "type": "int16", "role": "acc"}
    ]
    imus = [
        {"name": "1", "gyros": ["gyro1_x", "gyro1_y", "gyro1_z"], "map": "x,y,z"},
        {"name": "2", "gyros": ["gyro2_x", "gyro2_y", "gyro9_z"], "map": "-y,-x,-z"},
    ]
    spec = {"kind": "binary", "header": "AA", "fields": fields, "imus": imus}
    with pytest.raises(DataError, match=r"^dev\.toml: imus\[1\]\.gyros: 'gyro9_z' is not a channel of the"):
        parse_frame_spec(spec, "dev.toml")
    imus[1]["gyros"][2] = "gyro2_z"
    imus[0]["accels"] = ["acc1_x", "acc1_y", "acc1_z"]
    with pytest.raises(DataError, match=r"imus\[0\]\.accels: 'acc1_y' is not a channel"):
        parse_frame_spec(spec, "dev.toml")
    del imus[0]["accels"]
    assert parse_frame_spec(spec, "dev.toml").imus.map_texts() == ("x,y,z", "-y,-x,-z")
    del spec["imus"]
    assert parse_frame_spec(spec, "dev.toml").imus is None


def test_the_shipped_mimu4444_board_has_its_eight_imus_at_their_positions():
    path = resource_path("frames") / "mimu4444.toml"
    board = load_frame_spec(path).imus
    assert board is not None and [imu.name for imu in board.imus] == [str(i) for i in range(1, 9)]
    # odd IMUs on top, even ones on the bottom with (x, y, z) -> (-y, -x, -z)
    assert board.map_texts() == ("x,y,z", "-y,-x,-z") * 4
    assert read_array_description(path).map_texts() == board.map_texts()
    positions = MIMU_DIR / "IMU_positions.csv"
    if not positions.exists():
        pytest.skip(f"{positions} absent (the real MIMU4444 data)")
    table = np.loadtxt(positions, delimiter=",", skiprows=1, usecols=range(1, 9))  # rows x, y, z
    assert np.array_equal(np.array([imu.position_m for imu in board.imus]).T, table)
