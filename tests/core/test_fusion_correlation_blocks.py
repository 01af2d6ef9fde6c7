"""fusion_correlation of a long record without its detrended copy: the same numbers to the bit."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from vgyro_gui.core import correlation
from vgyro_gui.core.fusion import pipeline
from vgyro_gui.core.preprocess import detrend


@pytest.mark.parametrize("gyros", [2, 3, 8, 24])
@pytest.mark.parametrize("order", [0, 1, 3])
def test_the_blocked_correlation_is_the_copys_to_the_bit(monkeypatch, gyros, order):
    monkeypatch.setattr(correlation, "WHOLE_BYTES", 1 << 12)  # the blocked sums of an overnight record
    monkeypatch.setattr(pipeline, "WHOLE_BYTES", 1 << 12)
    rng = np.random.default_rng(gyros + order)
    shared = np.cumsum(rng.standard_normal(70_001)) * 1e-3
    data = rng.standard_normal((70_001, gyros)) * 0.01 + shared[:, None] + 5.0
    expected = correlation.correlation_matrix(detrend(data, order), detrend_order=None)  # as fuse does
    assert np.array_equal(pipeline.fusion_correlation(data, order), expected)


def test_it_holds_no_copy_of_the_record(monkeypatch):
    data = np.random.default_rng(1).standard_normal((1 << 20, 3))
    monkeypatch.setattr(correlation, "WHOLE_BYTES", 1 << 16)
    monkeypatch.setattr(pipeline, "WHOLE_BYTES", 1 << 16)
    pipeline.fusion_correlation(data[:1000], 3)  # imports
    tracemalloc.start()
    try:
        pipeline.fusion_correlation(data, 3)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 0.1 * data.nbytes  # blocks only (the copy was 1.15 x the data)
