"""A clock or counter jump that would make the regular grid huge is refused by the loader, naming the
line, before any grid is allocated; a very wide file is refused in one line, quickly."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.gaps import Gap
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.shape_limits import GRID_EXTRA, GRID_FACTOR, MAX_COLUMNS, MAX_GYROS, check_grid, grid_limit


def csv(path, header, rows):
    path.write_text(header + "\n" + "\n".join(",".join(f"{v:.3f}" for v in row) for row in rows) + "\n")
    return path


@pytest.mark.parametrize("jump", [1.7e9, 2e6])
def test_an_epoch_jump_in_t_is_refused_naming_the_line_with_little_memory(tmp_path, jump):
    t = np.arange(2000) / 100.0
    t[1000:] += jump
    path = csv(tmp_path / "epoch.csv", "t,gyro1", np.column_stack([t, np.full(2000, 0.01)]))
    tracemalloc.start()
    try:
        with pytest.raises(DataError, match=r"epoch.csv line 1002: the time jumps from 9.99 s") as info:
            load_recording(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "\n" not in str(info.value) and f"more than {GRID_FACTOR} x the 2000 samples" in str(info.value)
    assert peak < 50e6  # the refusal costs the file's columns, not the grid


def test_a_sequence_counter_jump_of_2_40_is_refused(tmp_path):
    seq = np.arange(2000, dtype=float)
    seq[1000:] += 2.0**40
    path = tmp_path / "seq.csv"
    path.write_text("seq,gyro1\n" + "\n".join(f"{int(s)},0.01" for s in seq) + "\n")
    with pytest.raises(DataError, match=r"seq.csv line 1002: .*1099511627776 samples missing"):
        load_recording(path)


def test_a_long_pause_within_the_limit_still_loads(tmp_path):
    t = np.arange(2000) / 100.0
    t[1000:] += 3000.0  # 300,000 missing samples: under 10 x 2000 + 1,000,000
    recording = load_recording(
        csv(tmp_path / "pause.csv", "t,gyro1", np.column_stack([t, np.full(2000, 0.01)]))
    )
    assert recording.missing == pytest.approx(300_000, abs=2)
    assert recording.samples + recording.missing <= grid_limit(recording.samples)


def test_check_grid_limit_is_exact():
    gap = Gap(5, 0.0, 1.0, GRID_FACTOR * 10 + GRID_EXTRA - 10)
    check_grid(10, [gap], 100.0, "x")  # exactly at the limit
    with pytest.raises(DataError, match="x row 6: the time jumps"):
        check_grid(10, [Gap(5, 0.0, 1.0, gap.missing + 1)], 100.0, "x")


def test_a_very_wide_file_is_refused_quickly(tmp_path):
    names = ",".join(f"gyro{i}" for i in range(MAX_GYROS + 1))
    rows = np.column_stack([np.arange(300) / 100.0, np.zeros((300, MAX_GYROS + 1))])
    path = csv(tmp_path / "wide.csv", "t," + names, rows)
    started = time.perf_counter()
    with pytest.raises(DataError, match=f"wide.csv: {MAX_GYROS + 1} gyro columns, more than the {MAX_GYROS}"):
        load_recording(path)
    assert time.perf_counter() - started < 10


def test_twenty_thousand_columns_are_refused_at_the_header(tmp_path):
    path = tmp_path / "wider.csv"
    row = ",".join(["0.001"] * 20_000)
    path.write_text("t," + ",".join(f"gyro{i}" for i in range(20_000)) + "\n")
    with path.open("a") as out:
        out.writelines(f"{k / 100:.2f},{row}\n" for k in range(300))
    started = time.perf_counter()
    with pytest.raises(DataError, match=f"wider.csv line 1: 20001 columns, more than the {MAX_COLUMNS}"):
        load_recording(path)
    assert time.perf_counter() - started < 3


def test_a_fusion_of_more_gyros_than_the_filter_handles_is_refused_at_once():
    from vgyro_gui.core.fusion.pipeline import MAX_FUSED_GYROS, fuse

    started = time.perf_counter()
    with pytest.raises(DataError, match=f"fusion of {MAX_FUSED_GYROS + 1} gyros: at most {MAX_FUSED_GYROS}"):
        fuse(np.zeros((100, MAX_FUSED_GYROS + 1)), 100.0)
    assert time.perf_counter() - started < 1


def test_a_live_clock_jump_is_a_restart_not_a_huge_block():
    """The live path's grid (io.gaps.fill_missing_rows): an epoch jump, a step back, a non-finite
    time and many gaps in one block never ask for more than MAX_FILLED_ROWS NaN rows."""
    from vgyro_gui.io.gaps import MAX_FILLED_ROWS, fill_missing_rows

    values = np.arange(8.0).reshape(4, 2)
    for t in ([0.0, 0.01, 1.7e9, 1.7e9 + 0.01], [5.0, 5.01, 1.0, 1.01], [0.0, 0.01, np.inf, np.nan]):
        grid_t, grid = fill_missing_rows(t, values, 100.0, previous_t=t[0] - 0.01)
        assert grid.shape == (4, 2) and np.array_equal(grid, values), t
        np.testing.assert_array_equal(grid_t, t)
    grid_t, grid = fill_missing_rows([1.7e9], [[1.0]], 100.0, previous_t=0.0)  # across two blocks
    assert grid.shape == (1, 1)
    # a gap every frame, each under the limit, together over it: the rows in all stay bounded
    t = np.arange(40) * (MAX_FILLED_ROWS / 10 / 100.0)
    grid_t, grid = fill_missing_rows(t, np.ones((40, 3)), 100.0)
    assert len(grid) <= 40 + MAX_FILLED_ROWS and np.count_nonzero(~np.isnan(grid[:, 0])) == 40
    assert np.all(np.diff(grid_t) > 0)
    # a jump just inside the limit is still filled, on the grid of the frame after it
    grid_t, grid = fill_missing_rows([0.0, MAX_FILLED_ROWS / 100.0], [[1.0], [2.0]], 100.0)
    assert len(grid) == MAX_FILLED_ROWS + 1 and np.isnan(grid[1:-1]).all()
    np.testing.assert_allclose(np.diff(grid_t), 0.01, rtol=1e-6)
