"""Hostile frame descriptions, sidecars, sessions and result files: each refused in one line naming
the file and the key, before any large allocation, never a hang or a traceback. Device nodes are
made with mknod in the test's directory (root only); the machine's own are not touched."""

from __future__ import annotations

import json
import os
import stat
import time

import numpy as np
import pytest

from vgyro_gui.acquisition.frame_spec import MAX_FIELDS, load_frame_spec
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import DOCUMENT_MAX_VALUES, check_shape, read_json, read_toml
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import read_analysis
from vgyro_gui.io.session import load_session
from vgyro_gui.io.writer import write_recording

GYRO = '[[fields]]\nname = "g"\nrole = "gyro"\ntype = "int16"\n'
BINARY = 'header = "A5 5A"\n'


def one_line(info) -> str:
    message = str(info.value)
    assert "\n" not in message
    return message


@pytest.fixture
def zero_device(tmp_path):
    """A character device like /dev/zero (1, 5), made in the test's directory (root only)."""
    if os.geteuid() != 0:
        pytest.skip("mknod of a character device needs root")
    node = tmp_path / "zero"
    os.mknod(node, stat.S_IFCHR | 0o444, os.makedev(1, 5))
    return node


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_a_description_that_is_a_fifo_or_a_device_is_refused_unread(tmp_path, zero_device, suffix):
    fifo = tmp_path / f"spec{suffix}"
    os.mkfifo(fifo)
    with pytest.raises(DataError, match="is a FIFO") as info:
        load_frame_spec(fifo)
    one_line(info)
    link = tmp_path / f"zero{suffix}"
    link.symlink_to(zero_device)
    with pytest.raises(DataError, match="is a character device"):
        load_frame_spec(link)


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("deep.toml", "a = " + "[" * 100_000 + "]" * 100_000 + "\n", "nested more than 64 levels"),
        ("inline.toml", "a = " + "{b = " * 2000 + "1" + "}" * 2000 + "\n", "nested more than 64 levels"),
        ("dotted.toml", "a" + ".a" * 5000 + " = 1\n", r"a\.a\.a.*nested more than 64 levels"),
        ("deep.json", "[" * 100_000 + "]" * 100_000, "nested more than 64 levels"),
        ("big.toml", "# " + "x" * (2 * 1024 * 1024) + "\n", "more than the 1.049 MB a frame description"),
    ],
)
def test_deep_or_large_descriptions_are_one_line(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(DataError, match=message) as info:
        load_frame_spec(path)
    assert one_line(info).startswith(str(path))


def test_repeat_groups_are_refused_before_they_are_unrolled(tmp_path):
    nested = "[[fields]]\nrepeat = 1000\n" + "[[fields.fields]]\nrepeat = 1000\n"
    nested += "[[fields.fields.fields]]\nrepeat = 1000\n[[fields.fields.fields.fields]]\n"
    nested += 'name = "g{i}"\nrole = "gyro"\ntype = "int16"\n'
    path = tmp_path / "repeat.toml"
    path.write_text(BINARY + nested)
    started = time.perf_counter()
    with pytest.raises(DataError, match=r"fields\[0\]\.fields\[0\]\.repeat: 1000 x 1000 fields") as info:
        load_frame_spec(path)
    assert time.perf_counter() - started < 2 and f"at most {MAX_FIELDS}" in one_line(info)


def test_a_two_value_sequence_counter_names_its_key(tmp_path):
    path = tmp_path / "seq.toml"
    path.write_text(BINARY + '[[fields]]\nname = "s"\nrole = "seq"\ntype = "uint8"\nwrap = 2\n' + GYRO)
    with pytest.raises(DataError, match=r"fields\[0\]\.wrap: 2 is not a whole number in 3\.\.256"):
        load_frame_spec(path)
    path.write_text(BINARY + '[[fields]]\nname = "s"\nrole = "seq"\ntype = "uint8"\nwrap = 3\n' + GYRO)
    assert load_frame_spec(path).seq.wrap == 3


def test_100000_ascii_columns_are_refused_fast(tmp_path):
    fields = [{"name": f"g{i}", "role": "gyro"} for i in range(100_000)]
    compact = tmp_path / "wide.json"
    compact.write_text(json.dumps({"kind": "ascii", "fields": fields}, separators=(",", ":")))
    repeated = tmp_path / "wide.toml"
    repeated.write_text('kind = "ascii"\n[[fields]]\nrepeat = 1000\n[[fields.fields]]\nrepeat = 100\n'
                        '[[fields.fields.fields]]\nname = "g{i}"\nrole = "gyro"\n')  # fmt: skip
    for path in (compact, repeated):
        started = time.perf_counter()
        with pytest.raises(DataError) as info:
            load_frame_spec(path)
        assert time.perf_counter() - started < 3, path
        assert one_line(info).startswith(str(path))


def test_check_shape_names_the_key_and_counts_without_recursion():
    deep: dict = {}
    inner = deep
    for _ in range(100):
        inner["k"] = {}
        inner = inner["k"]
    with pytest.raises(DataError, match=r"doc: k\.k\.k.*nested more than 64 levels deep, not a session"):
        check_shape(deep, "doc", "session")
    with pytest.raises(DataError, match=r"doc: list\[\d+\]: more than 10 values"):
        check_shape({"list": list(range(20))}, "doc", max_values=10)
    assert check_shape({"a": [1, {"b": 2}]}, "doc") == {"a": [1, {"b": 2}]}
    assert DOCUMENT_MAX_VALUES >= 1_000_000


def test_toml_and_json_readers_refuse_what_the_parsers_would_die_on(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text('a = "[[[[[[[[" # ' + "[" * 100 + "\nb = [[1], [2]]\n")
    assert read_toml(path) == {"a": "[[[[[[[[", "b": [[1], [2]]}  # brackets in strings do not nest
    path.write_text("this is = = not toml")
    with pytest.raises(DataError, match="not a valid toml"):
        read_toml(path)
    big = tmp_path / "many.json"
    big.write_text(json.dumps([0] * 30))
    with pytest.raises(DataError, match="more than 20 values"):
        read_json(big, max_values=20)


def test_hostile_sidecars_are_ignored_with_a_warning_never_read(tmp_path, zero_device):
    path = tmp_path / "REC.csv"
    write_recording(path, np.arange(200) / 100.0, np.zeros((200, 1)) + 0.01)
    sidecar = tmp_path / "REC.csv.json"
    sidecar.symlink_to(zero_device)
    other = tmp_path / "REC.json"
    os.mkfifo(other)
    recording = load_recording(path)
    assert any("sidecar ignored" in w and "character device" in w for w in recording.warnings)
    sidecar.unlink()
    os.mkfifo(sidecar)
    recording = load_recording(path)
    assert any("sidecar ignored" in w and "FIFO" in w for w in recording.warnings)


@pytest.mark.parametrize("reader", [load_session, read_analysis])
def test_hostile_session_and_result_files_are_one_line(tmp_path, zero_device, reader):
    fifo = tmp_path / "doc.json"
    os.mkfifo(fifo)
    deep = tmp_path / "deep.json"
    deep.write_text('{"a": ' + "[" * 10_000 + "]" * 10_000 + "}")
    for path in (fifo, zero_device, deep):
        with pytest.raises(DataError) as info:
            reader(path)
        assert one_line(info).startswith(str(path))
