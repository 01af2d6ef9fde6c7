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
