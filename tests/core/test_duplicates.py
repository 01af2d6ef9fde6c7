"""core.duplicates: the pair figures of one pass over the blocks equal the direct computation."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core import duplicates
from vgyro_gui.core.duplicates import same_sensor_pairs


def _direct(x: np.ndarray, follows: np.ndarray, i: int, j: int) -> tuple[float, float]:
    """The two figures of columns i, j from their whole difference series at once."""
    da, db = np.diff(x[:, i])[follows], np.diff(x[:, j])[follows]
    a, b = x[1:, i][follows], x[1:, j][follows]
    changes = (da != 0) | (db != 0)
    return float(np.corrcoef(da, db)[0, 1]), float(np.mean(a[changes] == b[changes]))


@pytest.mark.parametrize("quantum", [0.0, 0.005, 0.02])
def test_the_figures_over_blocks_equal_the_whole_record_at_once(monkeypatch, quantum):
    monkeypatch.setattr(duplicates, "_ROWS", 997)  # many blocks, of uneven kept rows
    rng = np.random.default_rng(3)
    x = rng.normal(size=(20_000, 5)) * 0.01 + np.array([0.0, 3.0, -2.0, 1e3, 0.5])  # means far apart
    x[:, 2] = x[:, 1] - 5.0 + rng.normal(size=20_000) * 1e-3  # nearly a copy of column 1
    if quantum:
        x = np.round(x / quantum) * quantum
    x[rng.random(20_000) < 0.02, 3] = np.nan
    at_rest = rng.random(20_000) > 0.2
    kept = np.isfinite(x).all(axis=1) & at_rest
    follows = kept[1:] & kept[:-1]
    sums = duplicates._PairSums.of(x, follows)
    for i in range(5):
        for j in range(i + 1, 5):
            rho, equal = sums.figures(i, j)
            expected = _direct(x, follows, i, j)
            assert rho == pytest.approx(expected[0], abs=1e-12)
            assert equal == expected[1]


def test_every_copy_among_many_columns_is_named_and_no_distinct_pair():
    rng = np.random.default_rng(4)
    x = rng.normal(size=(5_000, 8)) * 0.01
    x[:, 5] = x[:, 2]  # a copy
    x[:, 7] = x[:, 0] + 0.1  # a copy with an offset (the differences are the same)
    pairs = same_sensor_pairs(x)
    assert [(p.first, p.second) for p in pairs] == [(0, 7), (2, 5)]
    assert all(p.diff_correlation == pytest.approx(1.0) for p in pairs)


def test_a_fusion_inputs_first_rows_keep_their_rows_at_rest():
    """Distinct gyros turned together at 300 deg/s now and then: over every row their differences
    correlate at 0.98, at rest not at all. The first rows of an input (the Fusion tab's samples to use)
    keep the rows at rest, so that its duplicates check leaves the turns out as ``vgyro fuse`` does."""
    from vgyro_gui.core.fusion.recording_input import fusion_input
    from vgyro_gui.core.recording import Recording
    from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

    rate, samples = 100.0, 12_000
    data = simulate_array(PAPER_PRESET, samples, rate, seed=5)
    for start in range(1_000, samples - 400, 1_500):
        data[start : start + 300] += 300.0 * np.sin(np.linspace(0, 2 * np.pi, 300))[:, None]
    given = fusion_input(Recording(None, np.arange(samples) / rate, data, ("a", "b", "c"), rate))
    part = given.first(9_000)
    assert len(same_sensor_pairs(part.data)) == 3  # every row: the turns
    assert part.at_rest is not None and part.at_rest.shape == (9_000,)
    np.testing.assert_array_equal(part.at_rest, given.at_rest[:9_000])
    assert same_sensor_pairs(part.data, part.at_rest) == []


def test_many_pairs_are_named_a_few_and_counted():
    from vgyro_gui.core.duplicates import NOTE_PAIRS, same_sensor_message

    x = np.tile(np.random.default_rng(5).normal(size=(2_000, 1)), (1, 6))  # one sensor, six times
    pairs = same_sensor_pairs(x)
    message = same_sensor_message(pairs, tuple("abcdef"))
    assert len(pairs) == 15 and message.count(" and ") == NOTE_PAIRS + 1
    assert f"and {15 - NOTE_PAIRS} more pairs (6 gyros in all)" in message
