"""Reading recordings: formats, metadata, conversions, gaps, and a clean DataError for every bad file."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import DEFAULT_RATE_HZ, load_recording


def put(tmp_path, name: str, content: str | bytes):
    path = tmp_path / name
    if isinstance(content, str):
        path.write_bytes(content.encode("utf-8"))
    else:
        path.write_bytes(content)
    return path


def rejected(path, **kwargs) -> str:
    """The message of the DataError that loading ``path`` raises; it always names the file."""
    with pytest.raises(DataError) as info:
        load_recording(path, **kwargs)
    message = str(info.value)
    assert str(path) in message
    assert "\n" not in message
    return message


GOOD = "t,gyro1,gyro2,gyro3\n0.00,1,2,3\n0.01,1,2,3\n0.02,1,2,3\n"


# -- bad files -------------------------------------------------------------------------------------


def test_missing_file(tmp_path):
    assert "no such file" in rejected(tmp_path / "absent.csv")


def test_directory(tmp_path):
    assert "is a directory" in rejected(tmp_path)


@pytest.mark.parametrize("content", [b"", b"  \n\n \r\n"])
def test_empty_file(tmp_path, content):
    assert "the file is empty" in rejected(put(tmp_path, "empty.csv", content))


def test_comments_only(tmp_path):
    assert "only comment lines" in rejected(put(tmp_path, "c.csv", "# units: deg/s\n# nothing else\n"))


def test_header_only(tmp_path):
    message = rejected(put(tmp_path, "h.csv", "# a comment\nt,gyro1\n\n"))
    assert "header only (line 2), no data rows" in message


def test_non_numeric_cell_names_line_column_and_text(tmp_path):
    text = "# units: deg/s\nt,gyro1,gyro2\n0,1,2\n0.01,1,abc\n0.02,1,2\n"
    message = rejected(put(tmp_path, "n.csv", text))
    assert "n.csv line 4, column 'gyro2': 'abc' is not a number" in message


def test_line_numbers_count_comments_and_blank_lines_inside_the_data(tmp_path):
    text = "t,gyro1\n0,1\n# operator marker\n\n0.02,1\n0.03,x1\n"
    assert "line 6, column 'gyro1': 'x1' is not a number" in rejected(put(tmp_path, "m.csv", text))


def test_the_first_of_several_bad_lines_is_reported(tmp_path):
    text = "t,gyro1,gyro2\n" + "".join(f"{i / 100},1,2\n" for i in range(50)) + "0.5,1,b\n0.51,1\n0.52,c,2\n"
    assert "line 52, column 'gyro2': 'b' is not a number" in rejected(put(tmp_path, "s.csv", text))
    text = text.replace("0.5,1,b", "0.5,1,2")
    assert "line 53: 2 fields where the header has 3" in rejected(put(tmp_path, "r.csv", text))


def test_empty_cell(tmp_path):
    assert "line 3, column 'gyro1': empty cell" in rejected(
        put(tmp_path, "e.csv", "t,gyro1,gyro2\n0,1,2\n1,,2\n")
    )


def test_ragged_rows(tmp_path):
    message = rejected(put(tmp_path, "r.csv", "t,gyro1,gyro2\n0,1,2\n0.01,1\n0.02,1,2\n"))
    assert "line 3: 2 fields where the header has 3" in message
    message = rejected(put(tmp_path, "r2.csv", "t,gyro1\n0,1\n0.01,1,5\n0.02,1\n"))
    assert "line 3: 3 fields where the header has 2" in message


@pytest.mark.parametrize(("cell", "shown"), [("nan", "nan"), ("inf", "inf"), ("-Infinity", "-inf")])
def test_nan_and_inf(tmp_path, cell, shown):
    message = rejected(put(tmp_path, "f.csv", f"t,gyro1,gyro2\n0,1,2\n0.01,1,2\n0.02,{cell},2\n"))
    assert f"line 4, column 'gyro1': {shown} is not a finite number" in message


@pytest.mark.parametrize("t3", ["0.01", "0.005"])
def test_time_not_increasing(tmp_path, t3):
    message = rejected(put(tmp_path, "t.csv", f"t,gyro1\n0,1\n0.01,1\n{t3},1\n0.03,1\n"))
    assert f"line 4: t = {float(t3):g} s is not after t = 0.01 s on line 3" in message


def test_no_gyro_column(tmp_path):
    message = rejected(put(tmp_path, "g.csv", "t,host_t,seq\n0,5,1\n0.01,5.01,2\n"))
    assert "line 1: no gyro column (the columns are t, host_t, seq" in message


def test_numbers_instead_of_a_header(tmp_path):
    assert "numbers where the header row should be" in rejected(put(tmp_path, "x.csv", "0,1\n0.01,2\n"))


@pytest.mark.parametrize(
    ("header", "problem"),
    [
        ("t,gyro1,gyro1", "the column name 'gyro1' appears twice"),
        ("t,,gyro2", "column 2 of the header has no name"),
    ],
)
def test_bad_headers(tmp_path, header, problem):
    assert f"line 1: {problem}" in rejected(put(tmp_path, "b.csv", f"{header}\n0,1,2\n0.01,1,2\n"))


def test_binary_junk(tmp_path):
    junk = np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8).tobytes()
    assert "binary data" in rejected(put(tmp_path, "junk.csv", b"t,gyro1\n" + junk))


def test_png_renamed_csv(tmp_path):
    png = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(64))
    assert "this is a PNG image, not a text recording" in rejected(put(tmp_path, "plot.csv", png))


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-le", "utf-32"])
def test_utf16_and_utf32(tmp_path, encoding):
    path = put(tmp_path, "wide.csv", GOOD.encode(encoding))
    assert "UTF-16 (or UTF-32)" in rejected(path)


def test_npz_renamed_csv_is_recognised(tmp_path):
    path = tmp_path / "arrays.csv"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("gyros.npy", b"x")
    assert "ZIP archive" in rejected(path)


def test_latin1_comment_is_read_with_a_warning(tmp_path):
    path = put(tmp_path, "l.csv", "# temperature 25 \xb0C\n".encode("latin-1") + GOOD.encode())
    recording = load_recording(path)
    assert recording.comments == ("temperature 25 \xb0C",)
    assert any("not UTF-8 (line 1, byte 0xb0): read as Latin-1" in w for w in recording.warnings)


@pytest.mark.parametrize(("min_samples", "rows"), [(2, 1), (10, 3)])
def test_too_few_samples(tmp_path, min_samples, rows):
    path = put(tmp_path, "few.csv", "gyro1\n" + "1.5\n" * rows)
    message = rejected(path, min_samples=min_samples)
    plural = "s" if rows > 1 else ""
    assert f"{rows} data row{plural}, the analysis needs at least {min_samples}" in message


def test_angle_data_needs_one_row_more(tmp_path):
    path = put(tmp_path, "a.csv", "gyro1\n1\n2\n")
    assert load_recording(path, data_type="angle", min_samples=1).samples == 1
    assert "2 data rows, the analysis needs at least 3" in rejected(path, data_type="angle")


def test_bad_units_name_where_they_came_from(tmp_path):
    path = put(tmp_path, "u.csv", "# units: furlong/s\n" + GOOD)
    assert "u.csv line 1: unknown units 'furlong/s'" in rejected(path)
    assert "v.csv (units given): unknown units 'mph'" in rejected(put(tmp_path, "v.csv", GOOD), units="mph")
    assert "w.csv (data_type given): unknown data type 'phase'" in rejected(
        put(tmp_path, "w.csv", GOOD), data_type="phase"
    )
    assert "x.csv (rate_hz given): the sample rate must be a positive number" in rejected(
        put(tmp_path, "x.csv", GOOD), rate_hz=-5
    )


def test_bad_rate_in_sidecar_names_the_sidecar(tmp_path):
    path = put(tmp_path, "s.csv", "gyro1\n1\n2\n3\n")
    (tmp_path / "s.csv.json").write_text(json.dumps({"rate_hz": "fast"}))
    with pytest.raises(
        DataError, match=r"s\.csv\.json: the sample rate must be a positive number of Hz, not 'fast'"
    ):
        load_recording(path)


def test_seq_must_be_whole_numbers(tmp_path):
    path = put(tmp_path, "q.csv", "seq,gyro1\n1,0\n2.5,0\n3,0\n")
    assert "line 3, column 'seq': 2.5 is not a whole number" in rejected(path)


# -- npz --------------------------------------------------------------------------------------------


def test_npz_problems(tmp_path):
    not_zip = put(tmp_path, "text.npz", GOOD)
    assert "not a valid .npz archive" in rejected(not_zip)
    no_gyros = tmp_path / "nog.npz"
    np.savez(no_gyros, t=np.arange(3.0))
    assert "no 'gyros' array (the archive holds t)" in rejected(no_gyros)
    nan = tmp_path / "nan.npz"
    np.savez(nan, gyros=np.array([[1.0, 2.0], [np.nan, 1.0]]))
    assert "row 2, column 'gyro1': nan is not a finite number" in rejected(nan)
    short_t = tmp_path / "short.npz"
    np.savez(short_t, gyros=np.ones((4, 2)), t=np.arange(3.0))
    assert "'t' must be 4 numbers" in rejected(short_t)
    backwards = tmp_path / "back.npz"
    np.savez(backwards, gyros=np.ones(3), t=np.array([0.0, 0.2, 0.1]))
    assert "row 3: t = 0.1 s is not after t = 0.2 s on row 2" in rejected(backwards)


def test_npy_and_truncated_npz(tmp_path):
    npy = tmp_path / "a.npz"
    with open(npy, "wb") as out:
        np.save(out, np.ones((3, 2)))
    assert "a single NumPy array, not an .npz archive" in rejected(npy)
    whole = tmp_path / "whole.npz"
    np.savez_compressed(whole, gyros=np.random.default_rng(1).normal(size=(1000, 3)))
    cut = put(tmp_path, "cut.npz", whole.read_bytes()[:-300])
    assert "not a valid .npz archive" in rejected(cut)


def test_npz_reads_arrays_and_metadata(tmp_path):
    path = tmp_path / "r.npz"
    gyros = np.random.default_rng(3).normal(size=(50, 2))
    np.savez(path, gyros=gyros, names=np.array(["x", "y"]), units=np.array("rad/s"), rate_hz=np.array(25.0))
    recording = load_recording(path)
    np.testing.assert_allclose(recording.gyros, np.degrees(gyros), rtol=1e-15)
    assert recording.names == ("x", "y") and recording.rate_hz == 25.0 and recording.units == "rad/s"
    np.testing.assert_allclose(recording.t, np.arange(50) / 25.0)


# -- good files -------------------------------------------------------------------------------------


def test_one_gyro_without_time_is_valid(tmp_path):
    recording = load_recording(put(tmp_path, "one.csv", "gyro1\n0.5\n0.25\n0.125\n"))
    assert isinstance(recording, Recording)
    assert recording.n_gyros == 1 and recording.samples == 3 and recording.names == ("gyro1",)
    assert recording.rate_hz == DEFAULT_RATE_HZ
    assert any(f"assuming {DEFAULT_RATE_HZ:g} Hz" in w for w in recording.warnings)
    np.testing.assert_allclose(recording.t, [0.0, 0.01, 0.02])
    np.testing.assert_array_equal(recording.gyro(0), [0.5, 0.25, 0.125])
    np.testing.assert_array_equal(recording.gyro("gyro1"), recording.gyro(0))


def test_rate_from_comment_sidecar_argument_and_t(tmp_path):
    body = "gyro1\n1\n2\n3\n"
    assert load_recording(put(tmp_path, "c.csv", "# rate_hz: 50\n" + body)).rate_hz == 50.0
    side = put(tmp_path, "s.csv", body)
    (tmp_path / "s.csv.json").write_text(json.dumps({"rate_hz": 20, "units": "deg/h", "operator": "kim"}))
    from_sidecar = load_recording(side)
    assert from_sidecar.rate_hz == 20.0 and from_sidecar.units == "deg/h" and not from_sidecar.warnings
    np.testing.assert_allclose(from_sidecar.t, [0.0, 0.05, 0.1])
    assert load_recording(side, rate_hz=10).rate_hz == 10.0
    timed = load_recording(put(tmp_path, "t.csv", "t,gyro1\n0,1\n0.004,1\n0.008,1\n0.012,1\n"))
    assert timed.rate_hz == pytest.approx(250.0) and not timed.warnings


def test_recorder_style_sidecar_beside_the_full_name(tmp_path):
    path = put(tmp_path, "rec.csv", "t,host_t,seq,gyro1\n0,10.0,7,1\n0.01,10.01,8,1\n0.02,10.02,9,1\n")
    (tmp_path / "rec.csv.json").write_text(json.dumps({"units": "rad/s", "gaps": [], "markers": []}))
    recording = load_recording(path)
    assert recording.units == "rad/s"
    np.testing.assert_array_equal(recording.seq, [7, 8, 9])
    np.testing.assert_allclose(recording.host_t, [10.0, 10.01, 10.02])
    assert recording.names == ("gyro1",)


def test_broken_sidecar_is_ignored_with_a_warning(tmp_path):
    path = put(tmp_path, "k.csv", GOOD)
    (tmp_path / "k.csv.json").write_text('{"units": "rad/s",\n "rate_hz": ')
    recording = load_recording(path)
    assert recording.units == "deg/s"
    assert any("sidecar ignored: " in w and "k.csv.json line 2 column" in w for w in recording.warnings)


def test_declared_rate_that_t_contradicts_is_kept_with_a_warning(tmp_path):
    recording = load_recording(put(tmp_path, "d.csv", "# rate_hz: 100\nt,gyro1\n0,1\n0.02,1\n0.04,1\n"))
    assert recording.rate_hz == 100.0
    assert any("the rate is 100 Hz from" in w and "t shows 50 Hz" in w for w in recording.warnings)


@pytest.mark.parametrize(
    "text",
    [
        "t\tgyro1\tgyro2\n0\t1.5\t2\n0.01\t1.5\t2\n",
        "t;gyro1;gyro2\n0;1,5;2\n0,01;1,5;2\n",
        "t gyro1  gyro2\n0  1.5 2\n 0.01 1.5   2\n",
        "t|gyro1|gyro2\n0|1.5|2\n0.01|1.5|2\n",
        "\ufefft,gyro1,gyro2\r\n0,1.5,2\r\n0.01,1.5,2\r\n",
        '"t","gyro1","gyro2"\n0,1.5,2\n0.01,1.5,2\n',
        '"t","gyro1","gyro2"\n"0","1.5","2"\n"0.01","1.5","2"\n',
    ],
    ids=["tab", "semicolon-decimal-comma", "spaces", "pipe", "bom-crlf", "quoted-header", "quoted-cells"],
)
def test_delimiters_and_line_ends(tmp_path, text):
    recording = load_recording(put(tmp_path, "d.txt", text))
    assert recording.names == ("gyro1", "gyro2")
    np.testing.assert_allclose(recording.gyros, [[1.5, 2.0], [1.5, 2.0]])
    np.testing.assert_allclose(recording.t, [0.0, 0.01])


def test_whitespace_only_lines_are_skipped(tmp_path):
    recording = load_recording(put(tmp_path, "w.csv", "t,gyro1\n0,1\n   \n0.01,2\n\t\n0.02,3\n"))
    np.testing.assert_array_equal(recording.gyro(0), [1.0, 2.0, 3.0])


def test_other_column_names_are_gyros_and_keep_their_names(tmp_path):
    recording = load_recording(put(tmp_path, "n.csv", "T,x_rate,Y rate\n0,1,2\n0.01,1,2\n"))
    assert recording.names == ("x_rate", "Y rate") and recording.warnings == ()
    timed = load_recording(put(tmp_path, "time.csv", "time,gyro1\n0,1\n0.01,1\n"))
    assert timed.names == ("gyro1",)  # a column named time is the time (io.column_roles)
    np.testing.assert_allclose(timed.t, [0.0, 0.01])


def test_comments_and_metadata(tmp_path):
    text = (
        "# vgyro recording\n# units: deg/h\n# data: rate\nt,gyro1\n0,3600\n# marker: door opened\n0.01,7200\n"
    )
    recording = load_recording(put(tmp_path, "c.csv", text))
    assert recording.comments == ("vgyro recording", "units: deg/h", "data: rate", "marker: door opened")
    np.testing.assert_allclose(recording.gyro(0), [1.0, 2.0])
    assert recording.units == "deg/h"


def test_argument_overrides_the_file(tmp_path):
    recording = load_recording(put(tmp_path, "o.csv", "# units: deg/h\n" + GOOD), units="rad/s")
    assert recording.units == "rad/s"
    np.testing.assert_allclose(recording.gyro(0), np.degrees(1.0))


def test_angle_and_delta_angle_give_the_same_rates(tmp_path):
    rate_hz = 50.0
    rates = np.random.default_rng(7).normal(0.2, 0.05, (200, 2))
    angle = np.vstack([[0.0, 0.0], np.cumsum(rates / rate_hz, axis=0)])
    delta = rates / rate_hz

    def csv(values):
        return "g1,g2\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in values)

    from_angle = load_recording(put(tmp_path, "a.csv", "# data: angle\n" + csv(angle)), rate_hz=rate_hz)
    from_delta = load_recording(put(tmp_path, "d.csv", csv(np.radians(delta))), data_type="delta-angle",
                                units="rad/s", rate_hz=rate_hz)  # fmt: skip
    assert from_angle.data_type == "angle" and from_angle.samples == 200
    assert from_delta.data_type == "delta-angle" and from_delta.samples == 200
    np.testing.assert_allclose(from_angle.gyros, rates, atol=1e-12)
    np.testing.assert_allclose(from_delta.gyros, rates, rtol=1e-12)
    np.testing.assert_allclose(from_angle.t, np.arange(1, 201) / rate_hz)


# -- gaps -------------------------------------------------------------------------------------------


def test_time_gap_and_longest_segment(tmp_path):
    t = np.r_[np.arange(10), np.arange(15, 40)] / 100.0
    text = "t,gyro1\n" + "".join(f"{x:.2f},{i}\n" for i, x in enumerate(t))
    recording = load_recording(put(tmp_path, "gap.csv", text))
    assert [(g.index, g.missing) for g in recording.gaps] == [(10, 5)]
    assert recording.gaps[0].t_before == pytest.approx(0.09) and recording.gaps[0].t_after == pytest.approx(
        0.15
    )
    assert recording.rate_hz == pytest.approx(100.0)
    segment = recording.longest_segment()
    assert segment.samples == 25 and segment.gaps == ()
    np.testing.assert_array_equal(segment.gyro(0), np.arange(10, 35))
    assert segment.warnings[-1].startswith("using the longest gap-free segment: rows 11-35 of 35")
    assert load_recording(put(tmp_path, "nogap.csv", GOOD)).longest_segment().warnings == ()


def test_sequence_gaps_and_wrap_around(tmp_path):
    seq = [65533, 65534, 65535, 0, 1, 4, 5, 6]
    text = "seq,gyro1\n" + "".join(f"{s},0.5\n" for s in seq)
    recording = load_recording(put(tmp_path, "seq.csv", text))
    assert [(g.index, g.missing) for g in recording.gaps] == [(5, 2)]
    restart = load_recording(put(tmp_path, "restart.csv", "seq,gyro1\n100,0\n101,0\n102,0\n0,0\n1,0\n"))
    assert [g.index for g in restart.gaps] == [3]


def test_gap_in_angle_data_drops_the_difference_across_it(tmp_path):
    angle = np.r_[np.arange(5), np.arange(8, 12)] * 0.1  # 1 deg/s sampled at 10 Hz, 2 samples lost
    t = np.r_[np.arange(5), np.arange(7, 11)] / 10.0
    text = "# data: angle\nt,gyro1\n" + "".join(f"{a:.1f},{float(b)!r}\n" for a, b in zip(t, angle))
    recording = load_recording(put(tmp_path, "ga.csv", text))
    # 9 angles -> 8 intervals, minus the one across the gap
    assert recording.samples == 7
    np.testing.assert_allclose(recording.gyro(0), 1.0)
    # rates end at t = 0.1 ... 0.4, then 0.8 ...: 0.5, 0.6 and 0.7 are missing
    assert [(g.index, g.missing, g.t_before, g.t_after) for g in recording.gaps] == [(4, 3, 0.4, 0.8)]
    assert recording.longest_segment().samples == 4


def test_an_angle_sample_between_two_gaps_gives_no_rate(tmp_path):
    t = np.array([0.0, 0.1, 0.2, 0.5, 0.8, 0.9, 1.0])
    text = "# data: angle\nt,gyro1\n" + "".join(f"{x:.1f},{2 * x:.1f}\n" for x in t)
    recording = load_recording(put(tmp_path, "two.csv", text))
    np.testing.assert_allclose(recording.t, [0.1, 0.2, 0.9, 1.0])
    np.testing.assert_allclose(recording.gyro(0), 2.0)
    assert [(g.index, g.missing) for g in recording.gaps] == [(2, 6)]


# -- a recorder killed mid-write --------------------------------------------------------------------


@pytest.mark.parametrize("tail", ["0.03,1", "0.03,1.5,", "0.0", "0.03,1.5,2e"])
def test_partial_last_line_is_dropped_with_a_warning(tmp_path, tail):
    recording = load_recording(put(tmp_path, "p.csv", PARTIAL + tail))
    assert recording.samples == 3
    assert any("line 5: incomplete last line dropped" in w for w in recording.warnings)


PARTIAL = "t,gyro1,gyro2\n0,1,2\n0.01,1,2\n0.02,1,2\n"


def test_complete_last_line_without_newline_is_kept(tmp_path):
    recording = load_recording(put(tmp_path, "k.csv", PARTIAL + "0.03,1,2"))
    assert recording.samples == 4 and recording.warnings == ()


def test_partial_last_line_whose_time_is_cut_short(tmp_path):
    recording = load_recording(put(tmp_path, "c.csv", "gyro1,t\n1,0\n1,0.01\n1,0.02\n1,0.0"))
    assert recording.samples == 3
    assert any("line 5: incomplete last line dropped" in w for w in recording.warnings)


def test_a_bad_line_before_the_last_is_still_an_error(tmp_path):
    assert "line 4: 2 fields" in rejected(put(tmp_path, "b.csv", PARTIAL[:-9] + "0.02,1\n0.03,1,2"))


def test_recording_arrays_are_read_only(tmp_path):
    recording = load_recording(put(tmp_path, "ro.csv", GOOD))
    with pytest.raises(ValueError, match="read-only"):
        recording.gyros[0, 0] = 5.0


def test_time_from_the_sequence_counter_when_there_is_no_t(tmp_path):
    recording = load_recording(put(tmp_path, "s.csv", "# rate_hz: 10\nseq,gyro1\n5,0\n6,0\n9,0\n10,0\n"))
    np.testing.assert_allclose(recording.t, [0.0, 0.1, 0.4, 0.5])
    assert [(g.index, g.missing) for g in recording.gaps] == [(2, 2)]


def test_angle_units_for_rate_data_are_refused(tmp_path):
    message = rejected(put(tmp_path, "a.csv", "# units: rad\n" + GOOD))
    assert "a.csv line 1: rad is an angle unit; rate data is in deg/s, rad/s, deg/h" in message
    assert load_recording(put(tmp_path, "b.csv", "# units: rad\n# data: angle\n" + GOOD)).units == "rad"


def test_file_and_sidecar_that_disagree_earn_a_warning(tmp_path):
    path = put(tmp_path, "w.csv", "# units: deg/s\n# rate_hz: 100\n" + GOOD)
    (tmp_path / "w.csv.json").write_text(json.dumps({"units": "rad/s", "rate_hz": 100.0}))
    recording = load_recording(path)
    assert recording.units == "deg/s"
    assert [w for w in recording.warnings if "sidecar" in w] == [
        f"{path}: units is deg/s in the file, rad/s in the sidecar"
    ]


# -- fuzzing: whatever the bytes, a Recording or a DataError, never another exception -------------

_PIECES = st.sampled_from(
    ["t", "gyro1", "seq", "host_t", ",", ";", "\t", " ", "\n", "\r\n", "#", "# units: rad/s\n", "0", "1.5",
     "-2e-3", "nan", "inf", "x", "", "\x00", "\xb0", "65535", "0.01", "\n\n", '"']
)  # fmt: skip


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pieces=st.lists(_PIECES, max_size=40), raw=st.binary(max_size=64), as_bytes=st.booleans())
def test_any_file_gives_a_recording_or_a_data_error(tmp_path, pieces, raw, as_bytes):
    content = raw if as_bytes else "".join(pieces).encode("utf-8")
    path = put(tmp_path, "fuzz.csv", content)
    try:
        recording = load_recording(path, min_samples=1)
    except DataError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)
    else:
        assert recording.samples >= 1 and np.all(np.isfinite(recording.gyros))
        assert np.all(np.diff(recording.t) > 0)


def test_a_jittered_clock_is_read_as_its_mean_rate(tmp_path):
    """A logger stamping every 23 or 24 ms (mean 23.23 ms, 43.05 Hz): the median would say 43.48 Hz."""
    rng = np.random.default_rng(4)
    steps = np.where(rng.random(20_000) < 0.77, 0.023, 0.024)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    t[10_000:] += 2.0  # and a gap, left out of the mean
    path = tmp_path / "mpu.csv"
    path.write_text("t,g\n" + "\n".join(f"{v:.6f},{i % 7}" for i, v in enumerate(t)) + "\n")
    rec = load_recording(path)
    expected = 1.0 / steps[np.arange(steps.size) != 9_999].mean()
    assert rec.rate_hz == pytest.approx(expected, rel=1e-3) and abs(rec.rate_hz - 43.48) > 0.3
    assert rec.clock.jitter_s == pytest.approx(0.00042, rel=0.1) and len(rec.gaps) == 1
    assert load_recording(path, rate_hz=50.0).rate_hz == 50.0  # --rate overrides


def test_strong_jitter_and_a_millisecond_clock_get_notes(tmp_path):
    rng = np.random.default_rng(5)
    t = np.cumsum(0.01 * (1.0 + 0.35 * rng.uniform(-1.0, 1.0, 2_000)))
    path = tmp_path / "jitter.csv"
    path.write_text("t,g\n" + "\n".join(f"{v:.6f},{i % 5}" for i, v in enumerate(t)) + "\n")
    assert any("jitter by 20 %" in w for w in load_recording(path).warnings)
    ms = tmp_path / "ms.csv"
    ms.write_text("t,g\n" + "\n".join(f"{10 * i},{i % 5}" for i in range(2_000)) + "\n")
    assert any("--time-unit ms" in w for w in load_recording(ms).warnings)
    assert load_recording(ms, time_unit="ms").rate_hz == pytest.approx(100.0)


def test_dropped_frames_become_nan_rows_on_the_grid():
    from vgyro_gui.io.gaps import fill_missing_rows

    t = np.array([0.0, 0.01, 0.04, 0.05, 0.0601])  # 2 frames lost, then a little jitter
    values = np.arange(10.0).reshape(5, 2)
    grid_t, grid = fill_missing_rows(t, values, 100.0)
    assert grid.shape == (7, 2) and np.isnan(grid[2:4]).all()
    np.testing.assert_array_equal(grid[[0, 1, 4, 5, 6]], values)
    np.testing.assert_allclose(grid_t, [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.0601])
    # a drop just before the block, seen from the last frame fed
    grid_t, grid = fill_missing_rows([0.1, 0.11], [[1.0], [2.0]], 100.0, previous_t=0.07)
    assert grid.shape == (4, 1) and np.isnan(grid[:2]).all()
    np.testing.assert_allclose(grid_t, [0.08, 0.09, 0.1, 0.11])


def test_nan_gyro_cells_are_read_only_when_the_file_declares_them(tmp_path):
    body = "t,g1,g2\n" + "".join(f"{k / 100:.2f},{0.1 * k},{'nan' if k == 3 else 0.2}\n" for k in range(10))
    plain = tmp_path / "plain.csv"
    plain.write_text(body)
    with pytest.raises(DataError, match=r"plain.csv line 5, column 'g2': nan is not a finite number"):
        load_recording(plain)
    declared = tmp_path / "declared.csv"
    declared.write_text("# missing: nan\n" + body)
    rec = load_recording(declared)
    assert np.isnan(rec.gyros[3, 1]) and np.isnan(rec.gyros).sum() == 1
    assert any("1 gyro value not measured" in w for w in rec.warnings)
    empty = tmp_path / "empty.csv"
    empty.write_text("# missing: nan\n" + body.replace("0.30000000000000004,nan", "nan,nan"))
    with pytest.raises(DataError, match=r"empty.csv line 6: no gyro has a value"):
        load_recording(empty)
