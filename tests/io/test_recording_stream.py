"""``vgyro fuse --output``'s writer: CSV and .npz written block by block, the same file as
``write_recording`` of the whole table, nothing left behind on abort."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.io.recording_stream import RecordingStream
from vgyro_gui.io.writer import write_recording

RATE = 100.0
NAMES = ("gyro1", "gyro2", "vg1")
COMMENTS = ("vgyro fuse x.csv: gyro columns as fused", "two lines\nin one comment")


def _table(rows: int = 50_000) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    t = np.arange(rows) / RATE
    values = rng.normal(size=(rows, len(NAMES)))
    values[1000:1010] = np.nan  # a gap: not written
    values[2000, 1] = np.nan  # one value missing: written as NaN
    return t, values


def _streamed(path, t, values, block: int = 4096):
    stream = RecordingStream(path, NAMES, COMMENTS, RATE)
    for start in range(0, len(t), block):
        stream.write(t[start : start + block], values[start : start + block])
        assert not path.exists()  # in place only once complete
    return stream.close()


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_a_streamed_recording_is_the_file_write_recording_makes(tmp_path, suffix):
    t, values = _table()
    streamed = _streamed(tmp_path / f"streamed{suffix}", t, values)
    keep = ~np.isnan(values).all(axis=1)
    whole = write_recording(
        tmp_path / f"whole{suffix}", t[keep], values[keep], names=NAMES, comments=COMMENTS, rate_hz=RATE,
        missing=True,
    )  # fmt: skip
    if suffix == ".csv":
        assert streamed.read_text() == whole.read_text()
    else:
        with np.load(streamed) as got, np.load(whole) as expected:
            assert sorted(got.files) == sorted(expected.files)
            for key in expected.files:
                np.testing.assert_array_equal(got[key], expected[key])
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"streamed{suffix}", f"whole{suffix}"]


def test_an_aborted_npz_leaves_nothing_and_the_old_file_as_it_was(tmp_path):
    target = tmp_path / "out.npz"
    target.write_bytes(b"old")
    t, values = _table(10_000)
    stream = RecordingStream(target, NAMES, COMMENTS, RATE)
    stream.write(t[:5000], values[:5000])
    stream.abort()
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["out.npz"]


def test_rows_must_come_in_time_order(tmp_path):
    t, values = _table(3000)
    stream = RecordingStream(tmp_path / "out.npz", NAMES, COMMENTS, RATE)
    stream.write(t[500:], values[500:])
    with pytest.raises(ValueError, match="increase"):
        stream.write(t[:500], values[:500])
    stream.abort()
