"""A CSV recording's gyros hold the reader's memory alone, compacted (readers._own_memory): the time
columns are arrays of their own, so a caller that drops them gets their memory back (issue 32)."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.io.loader import load_recording


def _owner(array: np.ndarray) -> np.ndarray:
    while isinstance(array.base, np.ndarray):
        array = array.base
    return array


def _write(path, header: list[str], values: np.ndarray) -> None:
    rows = "".join(",".join(repr(float(v)) for v in row) + "\n" for row in values)
    path.write_text(",".join(header) + "\n" + rows)


@pytest.mark.parametrize(
    "header, gyros",
    [
        (["t", "gyro1", "gyro2", "gyro3"], [1, 2, 3]),
        (["gyro1", "gyro2", "t"], [0, 1]),
        (["t", "gyro1", "host_t", "gyro2"], [1, 3]),  # not side by side: a copy, the table let go
        (["t", "seq", "gyro1", "gyro2", "gyro3"], [2, 3, 4]),
    ],
)
def test_the_gyros_alone_keep_the_tables_memory(tmp_path, header, gyros):
    rows = 70_000  # more than one block of the compaction (65,536 rows)
    rng = np.random.default_rng(1)
    values = rng.standard_normal((rows, len(header)))
    for i, name in enumerate(header):
        if name in ("t", "host_t", "seq"):
            values[:, i] = np.arange(rows) / (100.0 if name != "seq" else 1.0)
    path = tmp_path / "rec.csv"
    _write(path, header, values)
    rec = load_recording(path)
    assert np.array_equal(rec.gyros, values[:, gyros])
    assert np.array_equal(rec.t, values[:, header.index("t")])
    if "host_t" in header:
        assert np.array_equal(rec.host_t, values[:, header.index("host_t")])
    if gyros == list(range(gyros[0], gyros[-1] + 1)):  # compacted in place, row-major as an .npz's
        assert rec.gyros.flags.c_contiguous
    owner = _owner(rec.gyros)
    assert owner.nbytes == rec.gyros.nbytes  # the other columns' memory given back
    assert not np.may_share_memory(rec.t, owner)
    assert rec.host_t is None or not np.may_share_memory(rec.host_t, owner)


def test_a_table_of_gyros_only_is_the_recording(tmp_path):
    values = np.random.default_rng(2).standard_normal((1000, 3))
    path = tmp_path / "rec.csv"
    _write(path, ["gyro1", "gyro2", "gyro3"], values)
    rec = load_recording(path, rate_hz=100.0)
    assert np.array_equal(rec.gyros, values)
    assert _owner(rec.gyros).nbytes == rec.gyros.nbytes


def test_a_dropped_last_row_stays_dropped(tmp_path):
    path = tmp_path / "cut.csv"
    path.write_text("t,gyro1,gyro2\n0,1,2\n0.01,3,4\n0.02,5,6\n0.0,7,8")  # no line end, t back: dropped
    rec = load_recording(path)
    assert rec.gyros.tolist() == [[1, 2], [3, 4], [5, 6]] and rec.t.tolist() == [0, 0.01, 0.02]
    assert _owner(rec.gyros).nbytes == rec.gyros.nbytes
