"""The min/max levels the Fusion tab draws long series from (gui/fusion/peak_levels.py): a one-sample spike
shows at every zoom, each level is the min/max of the samples it covers, gaps stay gaps, memory is bounded."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.gui.fusion.peak_levels import PeakLevels


def _levels(x: np.ndarray, rate_hz: float = 100.0, blocks: int = 7, **kw) -> PeakLevels:
    levels = PeakLevels(x.size, rate_hz, **kw)
    for end in np.linspace(0, x.size, blocks + 1).astype(int)[1:]:  # as the filters hand it over
        levels.extend(x[:end])
    return levels


def test_a_one_sample_spike_shows_at_every_zoom_and_level():
    rng = np.random.default_rng(5)
    x = rng.normal(0.0, 0.01, 3_000_017)  # 8 h at 100 Hz, and a last bin shorter than the others
    x[1_234_567] = 0.9
    levels = _levels(x, fine_bins=2**16)
    spike_t = 1_234_567 / 100.0
    assert levels.base == -(-x.size // 2**16)
    for x0, x1, pixels in ((0.0, levels.end_s, 1200), (spike_t - 600, spike_t + 600, 800),
                           (spike_t - 2, spike_t + 2, 1000), (spike_t - 0.5, spike_t + 1, 300)):  # fmt: skip
        t, y = levels.view(x0, x1, pixels)
        assert y.max() == pytest.approx(0.9, rel=1e-6), (x0, x1)  # never averaged away
        assert t[0] <= max(x0, 0.0) and t[-1] >= min(x1, levels.end_s) - 2 * (t[1] - t[0])
        assert y.size <= 4 * pixels + 8  # about two points a pixel, whatever the record's length


def test_each_level_is_the_min_and_max_of_its_samples():
    x = np.random.default_rng(2).normal(0.0, 1.0, 100_003)
    levels = _levels(x, fine_bins=1_000)  # base 101
    t, y = levels.view(0.0, levels.end_s, 200)  # bins of 4 x 101 samples
    size = round(2 * (t[2] - t[0]) * 100.0) // 2
    assert size == 4 * levels.base
    bins = [x[a : a + size] for a in range(0, x.size, size)]
    np.testing.assert_allclose(y[0::2], [b.min() for b in bins], rtol=1e-6)
    np.testing.assert_allclose(y[1::2], [b.max() for b in bins], rtol=1e-6)
    np.testing.assert_allclose(t[0::2], np.arange(len(bins)) * size / 100.0)


def test_a_short_series_is_drawn_as_it_is_when_zoomed_in_and_gaps_stay_gaps():
    x = np.sin(np.arange(5_000) / 50.0)
    x[1_000:1_400] = np.nan  # no sample there
    levels = _levels(x, rate_hz=10.0)
    assert levels.base == 1
    t, y = levels.view(50.0, 250.0, 3_000)  # more pixels than samples: the samples themselves
    np.testing.assert_allclose(t, np.arange(499, 2_501) / 10.0)  # one sample beyond each edge
    np.testing.assert_allclose(y, x[499:2_501], rtol=1e-6)
    t, y = levels.view(0.0, levels.end_s, 100)
    gap = (t >= 100.0 + 3.2) & (t < 140.0 - 3.2)  # bins wholly inside the gap
    assert gap.any() and np.isnan(y[gap]).all() and np.isfinite(y[~gap]).sum() > 0.8 * (~gap).sum()


def test_the_levels_memory_does_not_grow_with_the_record():
    small, large = PeakLevels(10**6, 1000.0), PeakLevels(4 * 10**7, 1000.0)
    size = sum(a.nbytes for a in (*large._lo, *large._hi))
    assert size <= 4.5 * 2**18 * 4 and size <= 1.1 * sum(a.nbytes for a in (*small._lo, *small._hi))
