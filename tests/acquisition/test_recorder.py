"""Recorder: rows and times, counters, gaps, markers, no overwrite, the sidecar, sync to disk."""

from __future__ import annotations

import json

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.ring_buffer import FrameBlock, ReconnectGap
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording


def block(seq, host0=100.0, rate_hz=100.0, device_t=None, gap=None) -> FrameBlock:
    seq = np.asarray(seq, dtype=np.int64)
    rates = np.column_stack([seq * 0.001, -seq * 0.002, np.full(len(seq), 0.125)])
    return FrameBlock(host0 + seq / rate_hz, seq, rates, device_t, gap)


def read_rows(path):
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    header = next(line for line in lines if not line.startswith("#"))
    rows = [[float(x) for x in line.split(",")] for line in lines[len(comments) + 1 :]]
    data = np.array(rows).reshape(len(rows), len(header.split(",")))
    return comments, header, data


def make(path, **kw) -> Recorder:
    return Recorder(path, 3, 100.0, "ascii", PortSettings(), port="/dev/pts/99", **kw)


def test_rows_times_and_counters(tmp_path):
    path = tmp_path / "rec.csv"
    with make(path) as rec:
        rec.submit(block(range(1000, 1010)))
        rec.submit(block([1010, 1013, 1014]))  # 1011, 1012 never arrived
        rec.update_counters(parse_errors=4, checksum_errors=1, reconnects=0)
    comments, header, data = read_rows(path)
    assert header == "t,host_t,seq,gyro1,gyro2,gyro3"
    assert "# units: deg/s" in comments
    assert data.shape == (13, 6)
    np.testing.assert_allclose(data[:, 0], (data[:, 2] - 1000) / 100.0, atol=1e-9)
    np.testing.assert_allclose(data[:, 1], (data[:, 2] - 1000) / 100.0, atol=1e-6)
    assert np.all(np.diff(data[:, 0]) > 0)
    np.testing.assert_allclose(data[:, 3:], block(data[:, 2].astype(int)).rates, rtol=1e-8)
    assert (rec.frames, rec.dropped) == (13, 2)
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["counters"] == {
        "frames": 13,
        "dropped": 2,
        "rejected": 0,
        "invalid_frames": 0,
        "parse_errors": 4,
        "checksum_errors": 1,
        "reconnects": 0,
    }
    assert meta["complete"] is True and meta["units"] == "deg/s" and meta["data_type"] == "rate"
    assert meta["rate_hz"] == 100.0 and meta["wire_format"] == "ascii" and meta["port"] == "/dev/pts/99"
    assert meta["port_settings"]["baud"] == 115200 and meta["time_source"] == "sequence"
    assert meta["start_time"].startswith("20") and meta["seconds"] == pytest.approx(0.14)
    assert meta["gaps"] == []  # two missing frames are counted, not listed


def test_frames_out_of_order_are_rejected_so_t_stays_strictly_increasing(tmp_path):
    path = tmp_path / "rec.csv"
    with make(path) as rec:
        rec.submit(block([5, 6, 7]))
        rec.submit(block([7, 3, 8, 8, 9]))
    _, _, data = read_rows(path)
    np.testing.assert_array_equal(data[:, 2], [5, 6, 7, 8, 9])
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["counters"]["rejected"] == 3 and meta["counters"]["dropped"] == 0


def test_device_time_stamps_give_t_when_the_format_carries_them(tmp_path):
    path = tmp_path / "rec.csv"
    with make(path) as rec:
        rec.submit(block([1, 2, 3], device_t=np.array([50.0, 50.011, 50.019])))
    _, _, data = read_rows(path)
    np.testing.assert_allclose(data[:, 0], [0.0, 0.011, 0.019], atol=1e-9)
    assert json.loads(sidecar_path(path).read_text())["time_source"] == "device"


def test_a_reconnection_and_a_long_silence_are_listed_as_gaps_and_show_as_jumps_in_t(tmp_path):
    path = tmp_path / "rec.csv"
    with make(path) as rec:
        rec.submit(block(range(0, 50)))
        rec.submit(block(range(170, 200), gap=ReconnectGap(100.49, 101.7, 49, 170)))
        rec.submit(block(range(400, 410)))  # 200 missing, no reconnection: a silence of 2 s
        rec.mark("tilt table")
    _, _, data = read_rows(path)
    assert np.diff(data[:, 0]).max() == pytest.approx(2.01)
    meta = json.loads(sidecar_path(path).read_text())
    first, second = meta["gaps"]
    assert first["reconnect"] and (first["seq_before"], first["seq_after"], first["missing"]) == (
        49,
        170,
        120,
    )
    assert (first["t_before"], first["t_after"]) == pytest.approx((0.49, 1.70))
    assert not second["reconnect"] and second["missing"] == 200
    assert meta["counters"]["dropped"] == 320 and meta["counters"]["frames"] == 90
    (marker,) = meta["markers"]
    assert marker["label"] == "tilt table" and marker["t"] == pytest.approx(4.09)


def test_an_existing_file_is_never_overwritten_without_force(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_text("precious\n")
    with pytest.raises(DataError, match="rec.csv: file already exists"):
        make(path)
    assert path.read_text() == "precious\n"
    with make(path, force=True) as rec:
        rec.submit(block([1]))
    assert path.read_text().splitlines()[-1].startswith("0.000000000,")


def test_rows_reach_the_disk_within_a_second_while_recording(tmp_path):
    path = tmp_path / "rec.csv"
    rec = make(path)
    try:
        rec.submit(block(range(20)))
        assert poll(lambda: len(read_rows(path)[2]) == 20)
        assert poll(lambda: json.loads(sidecar_path(path).read_text())["counters"]["frames"] == 20)
        assert json.loads(sidecar_path(path).read_text())["complete"] is False
    finally:
        rec.close()


def test_a_recording_and_its_partial_last_line_open_with_the_loader(tmp_path):
    path = tmp_path / "rec.csv"
    with make(path) as rec:
        rec.submit(block(range(7, 207)))
        rec.submit(block(range(307, 407)))  # a second of silence: a jump in t
    recording = load_recording(path)
    assert recording.samples == 300 and recording.rate_hz == 100.0 and recording.units == "deg/s"
    np.testing.assert_array_equal(recording.seq, np.r_[7:207, 307:407])
    np.testing.assert_allclose(recording.t, (recording.seq - 7) / 100.0, atol=1e-9)
    np.testing.assert_allclose(recording.gyros, block(recording.seq).rates, rtol=1e-8)
    assert len(recording.gaps) == 1 and recording.warnings == ()
    text = path.read_text()
    path.write_text(text[: len(text) - 20])  # what a kill in the middle of a write leaves
    cut = load_recording(path)
    assert cut.samples == 299 and "incomplete last line" in cut.warnings[0]
    path.write_text(text[:-3])  # cut after a digit: the last row parses, as a wrong value
    cut = load_recording(path)
    assert cut.samples == 299 and "was cut short" in cut.warnings[0]
    path.with_name("rec.csv.json").unlink()  # another tool's file may end without a newline: kept
    assert load_recording(path).samples == 300


def test_a_recorder_that_finds_the_disk_full_leaves_nothing_half_made(full_filesystem):
    """The sidecar goes through io.outputs (its temporary file and in-place fallback): a recorder
    started on a full disk fails in one line and leaves neither a CSV nor a temporary file."""
    with pytest.raises(DataError, match="rec.csv: cannot write the recording: .*No space left"):
        Recorder(full_filesystem / "rec.csv", 3, 100.0, "ascii", PortSettings(), port="/dev/pts/99")
    assert sorted(p.name for p in full_filesystem.iterdir()) == ["filler"]
