"""Memory of the analysis steps on long records, pinned cheaply (issue 32, item 2: overnight records).

An overnight record (12 h x 3 gyros at 1 kHz) is 4.3e7 samples a gyro: one float64 column is 0.35 GB,
the record 1.04 GB. Its analysis fits in about 2.5 GB only if no step holds more than about two
record-length columns beside the record itself (and its time column). Each test runs one step on
2^20 samples under ``tracemalloc`` (numpy reports its arrays to it) and compares the step's peak to one
column (2^20 float64: 8 MB); the bounds say why. The overnight benchmark
(``tests/benchmarks/bench_overnight.py``) measures the whole commands.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from vgyro_gui.core import correlation
from vgyro_gui.core.allan.noise_id import lag1_autocorrelation
from vgyro_gui.core.analysis import GYRO_WORK_COLUMNS, PARALLEL_WORK_BYTES, parallel_gyros
from vgyro_gui.core.motion import find_motion
from vgyro_gui.core.preprocess import detrend, detrend_present
from vgyro_gui.core.spikes import WINDOW, find_spikes, neighbour_mean, quantum
from vgyro_gui.core.stuck import find_stuck
from vgyro_gui.io.gaps import find_gaps

ROWS = 1 << 20
COLUMN = ROWS * 8  # bytes of one float64 column


@pytest.fixture(scope="module")
def record() -> np.ndarray:
    """Three gyros of white noise, 2^20 samples (deg/s)."""
    return np.random.default_rng(32).standard_normal((ROWS, 3)) * 0.01


def peak_columns(step, *args) -> float:
    """The traced peak of ``step(*args)`` above what was held before, in float64 columns of ``ROWS``."""
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        step(*args)
        return (tracemalloc.get_traced_memory()[1] - before) / COLUMN
    finally:
        tracemalloc.stop()


def test_the_correlation_sums_its_detrended_blocks_without_a_copy(record, monkeypatch):
    monkeypatch.setattr(correlation, "WHOLE_BYTES", 0)  # as for an overnight record
    # was 3.3 columns: the detrended record (3 columns) and more
    assert peak_columns(correlation.correlation_matrix, record, 3) < 1.0


def test_the_blocked_correlation_is_that_of_the_detrended_record(record, monkeypatch):
    whole = correlation.correlation_matrix(record, 3)  # 25 MB: detrended whole, as always
    x = detrend(record, 3)
    expected = (x.T @ x) / np.sqrt(np.outer(np.sum(x * x, axis=0), np.sum(x * x, axis=0)))
    np.fill_diagonal(expected, 1.0)
    np.testing.assert_allclose(whole, expected, rtol=1e-13, atol=1e-15)
    monkeypatch.setattr(correlation, "WHOLE_BYTES", 0)
    np.testing.assert_allclose(correlation.correlation_matrix(record, 3), whole, rtol=1e-12, atol=1e-15)


def test_motion_holds_no_copy_of_the_gyros(record):
    # was 6.3 columns (|x - b| / s of all gyros at once, a cumulative count, int64 run edges): now the
    # excursion z, one gyro's samples for its median, and flags of a byte a row
    assert peak_columns(find_motion, record, 1000.0) < 3.0


def test_motion_still_finds_a_turn(record):
    turned = record.copy()
    turned[100_000:101_000, 1] += 30.0
    motion = find_motion(turned, 1000.0)
    (start,), (stop,) = motion.starts, motion.stops  # one stretch: the turn, its edges bridged over noise
    assert 100_000 - 500 < start <= 100_000 and 101_000 <= stop < 101_000 + 500


def test_spikes_take_two_work_columns_at_a_time(record):
    # was 4.4 columns (padded copies, a cumulative sum, each residual and its size): now the two
    # residuals' sizes only (the neighbour median's and the neighbour mean's), no padded copy
    assert peak_columns(find_spikes, record) < 3.0  # measured 2.4-2.7


def test_the_neighbour_mean_runs_its_sum_in_chunks_to_the_same_numbers():
    x = np.cumsum(np.random.default_rng(5).standard_normal(3 * 8192 + 7))
    h = WINDOW // 2
    sums = np.concatenate([[0.0], np.cumsum(np.pad(x, h, mode="edge"))])
    assert np.array_equal(neighbour_mean(x), (sums[WINDOW:] - sums[:-WINDOW] - x) / (WINDOW - 1))


def test_a_noisy_record_has_no_run_arrays(record):
    # was 4.4 columns (run starts, lengths, values of every sample: no two equal in a row)
    assert peak_columns(find_stuck, record) < 1.0


def test_the_quantum_is_the_smallest_step_read_in_blocks(record):
    quantized = np.round(record[:, 0] / 0.004) * 0.004
    assert peak_columns(quantum, quantized) < 0.5
    steps = np.abs(np.diff(quantized))
    assert quantum(quantized) == steps[steps > 0].min()


def test_the_lag1_autocorrelation_centres_a_block_at_a_time(record):
    z = np.cumsum(record[:, 0])
    assert peak_columns(lag1_autocorrelation, z) < 0.5
    centred = z - z.mean()
    expected = np.dot(centred[:-1], centred[1:]) / np.dot(centred, centred)
    assert lag1_autocorrelation(z) == pytest.approx(expected, rel=1e-12)


def test_the_gaps_need_the_steps_and_the_quantile_only():
    t = np.arange(ROWS) / 1000.0
    t[500_000:] += 0.5  # one gap of 500 samples
    # was 3.1 columns: every step's missing count as float and int64 arrays
    assert peak_columns(find_gaps, t) < 2.5
    (gap,) = find_gaps(t)
    assert (gap.index, gap.missing) == (500_000, 500)


def overwritten(data: np.ndarray, order: int) -> float:
    """:func:`detrend_present` of a copy of ``data`` overwritten, checked against the plain one; its peak in
    columns of ``data``."""
    expected = detrend_present(data, order)
    given = data.copy()
    tracemalloc.start()
    try:
        result = detrend_present(given, order, overwrite=True)
        extra = tracemalloc.get_traced_memory()[1] / (len(data) * 8)
    finally:
        tracemalloc.stop()
    assert np.shares_memory(result, given)
    assert np.array_equal(result, expected, equal_nan=True)
    return extra


def test_an_overwritten_detrend_is_the_same_numbers_in_the_same_array(record):
    # fuse's detrend in place: no second record (3 columns), the masks of the samples present only
    assert overwritten(record, 0) < 1.0
    assert overwritten(record, 3) < 1.0
    holed = record[: ROWS // 8].copy()  # an eighth: the fit over the samples present is slower
    holed[10:20, 1] = np.nan
    assert overwritten(holed, 3) < 3.0  # its blocks are large beside 2^17 rows: the bound is looser


def test_the_allan_deviation_takes_about_two_work_columns(record):
    """The phase and the noise identification's averages (what GYRO_WORK_COLUMNS counts), and fixed
    buffers (2.4 MB: 0.3 of these columns, 0.007 of an overnight one)."""
    from vgyro_gui.core.allan.deviation import allan_deviation

    allan_deviation(record[:1000, 0], 1000.0)  # its imports are not its work
    assert peak_columns(allan_deviation, record[:, 0], 1000.0) <= GYRO_WORK_COLUMNS + 0.3


def test_an_overnight_records_gyros_are_analysed_one_at_a_time():
    """Two at once would add 0.7 GB to an overnight analysis; an 8 h record at 100 Hz keeps both cores."""
    assert parallel_gyros(int(12 * 3600 * 1000)) == 1
    assert parallel_gyros(int(8 * 3600 * 100)) >= 2
    assert parallel_gyros(int(PARALLEL_WORK_BYTES / (2 * GYRO_WORK_COLUMNS * 8))) == 2
