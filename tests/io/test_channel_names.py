"""The one naming rule: a gyro name enters vgyro only if vgyro's own files read it back as the same gyro.

The property test draws names from an alphabet rich in what breaks files (delimiters, quotes, line
breaks, spaces, '#', brackets and unit words, the prefixes of other roles, case twins): every name
list is either refused where it enters (an ``.npz``'s ``names``) with one line, or written by
vgyro (CSV, TSV and ``.npz``) and read back with the same names, values and units."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.errors import DataError
from vgyro_gui.io.channel_names import gyro_name_problem, repeated_name, writable_gyro_names
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.readers import read_npz
from vgyro_gui.io.writer import write_recording

#: the examples of the property test a run makes (the note quotes this number)
EXAMPLES = 150

#: pieces names are made of: plain words, what other roles are called, units, breakers
PIECES = st.sampled_from(
    [
        "gyro", "x", "Z", "1", "_", " ", "-", "µ", "°", "t", "T", "host_t", "seq", "counter", "time",
        "stamp", "acc", "temp", "mag", "a_", "norm", "abs", "_dps", "_rad", "_s", "_ms", " [rad/s]",
        "(deg/s)", "[0]", ",", ";", "|", "\t", "\n", '"', "'", "#", "clipping", "vg1",
    ]
)  # fmt: skip
NAMES = st.lists(st.lists(PIECES, min_size=1, max_size=4).map("".join), min_size=1, max_size=4)


@pytest.mark.parametrize(
    "name, why",
    [
        ("t", "time or frame-counter"),
        ("host_t", "time or frame-counter"),
        ("counter", "time or frame-counter"),
        ("time", "left out"),
        ("Zeit [s]", "left out"),
        ("gyro_s", "left out"),
        ("acc_x", "accelerometer"),
        ("a_x", "accelerometer"),
        ("temp_board", "temperature"),
        ("norm", "magnitude"),
        ("x_clipping", "clipping"),
        ("gx [rad/s]", "unit"),
        ("gx_dps", "unit"),
        ("gyro_rad[0]", "unit"),
        ("g,x", "comma"),
        ("g\tx", "tab"),
        ("g\nx", "line break"),
        ('g"x', "quote"),
        ("#gx", "comment"),
        (" gx", "space"),
        ("", "blank"),
    ],
)
def test_a_name_another_role_or_a_broken_header_would_take_is_refused_with_its_reason(name, why):
    problem = gyro_name_problem(name)
    assert problem is not None and why in problem and "\n" not in problem


@pytest.mark.parametrize("name", ["gyro1", "x", "Drehrate X", "µ-gyro", "vg1", "imu3_z", "g;1", "g|1"])
def test_ordinary_names_pass(name):
    assert gyro_name_problem(name) is None


def test_repeats_are_found_ignoring_case():
    assert repeated_name(["gx", "gy", "GX"]) == "GX"
    assert repeated_name(["gx", "gy"]) is None


def test_writable_names_keep_what_survives_and_rename_the_rest_without_clashes():
    names, notes = writable_gyro_names(["vg1", "gyro1", "gyro_rad[0]", "GYRO1"], taken=("vg1", "vg2"))
    assert names == ("gyro1_2", "gyro1", "gyro3", "gyro4")
    assert len({n.lower() for n in (*names, "vg1", "vg2")}) == 6
    assert [note.split()[1] for note in notes] == ["gyro1_2", "gyro3", "gyro4"]
    assert "'gyro_rad[0]'" in notes[1]


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(names=NAMES)
def test_every_name_list_is_refused_where_it_enters_or_reads_back_the_same(tmp_path_factory, names):
    rows = 40
    values = np.arange(rows * len(names), dtype=float).reshape(rows, len(names)) * 1e-3
    buf = io.BytesIO()
    np.savez(buf, t=np.arange(rows) / 100.0, gyros=values, names=np.array(names))
    try:
        entered = read_npz(buf.getvalue(), "in.npz")
    except DataError as error:
        assert str(error).startswith("in.npz: 'names'") and "\n" not in str(error)
        assert any(gyro_name_problem(n) for n in names) or repeated_name(names) is not None
        return
    assert entered.names == tuple(names)
    folder = tmp_path_factory.mktemp("names")
    for suffix in (".csv", ".tsv", ".npz"):
        path = write_recording(folder / f"out{suffix}", np.arange(rows) / 100.0, values, names=names)
        back = load_recording(path)
        assert back.names == tuple(names), suffix
        assert back.units == "deg/s" and back.aux == {}
        np.testing.assert_allclose(back.gyros, values, rtol=1e-11, atol=1e-15)
