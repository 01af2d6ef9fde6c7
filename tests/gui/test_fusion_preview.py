"""The Fusion tab's previews while the filters run: the same running 1-sigma as the finished output,
a peak-decimated curve that keeps every bin's extremes, and no sample read twice."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.gui.fusion.preview import OutputPreview, RunningSums

#: bins across a preview drawn in these tests
PREVIEW_BINS = 2000


def _series(samples: int = 100_000, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return 2.0 + np.cumsum(rng.normal(0, 1e-3, samples)) + rng.normal(0, 0.05, samples)


def running_std(x: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    """The running 1-sigma of the whole of ``x``, read at once."""
    sums = RunningSums(x.size, start)
    sums.extend(x)
    return sums.curve()


def test_running_std_is_the_std_of_the_samples_so_far_without_the_missing_ones():
    x = _series(20_000)
    x[5_000:5_300] = np.nan  # a gap in the output
    k, sigma = running_std(x, 400)
    assert k[0] == 402 and np.all(np.diff(k) > 0) and k[-1] == x.size
    for i in (0, 10, len(k) // 2, len(k) - 1):
        expected = np.nanstd(x[400 : k[i]])
        assert sigma[i] == pytest.approx(expected, rel=1e-9)


def test_running_sums_fed_block_by_block_equal_the_finished_output():
    x = _series()
    whole = running_std(x, 1_000)
    sums = RunningSums(x.size, 1_000)
    for end in range(0, x.size, 6_553):  # like the filters' blocks: the output so far, growing
        sums.extend(x[:end])
    sums.extend(x)
    k, sigma = sums.curve()
    np.testing.assert_array_equal(k, whole[0])
    np.testing.assert_allclose(sigma, whole[1], rtol=1e-12)


def test_the_preview_keeps_each_bins_extremes_and_reads_each_sample_once():
    x = _series(250_000)
    x[123_456] = 40.0  # a spike must stay visible in the preview
    preview = OutputPreview(x.size, 100.0, warmup=2_000)
    for end in range(0, x.size + 1, 10_000):
        preview.extend(x[:end])
    t, y = preview.levels.view(0.0, preview.levels.end_s, PREVIEW_BINS)
    assert PREVIEW_BINS <= y.size // 2 <= 2 * PREVIEW_BINS and t.size == y.size and np.all(np.diff(t) > 0)
    size = round(2 * (t[2] - t[0]) * 100.0) // 2  # samples a bin drawn
    bins = x[: (x.size // size) * size].reshape(-1, size)
    whole = bins.shape[0]
    np.testing.assert_allclose(y[0::2][:whole], bins.min(axis=1), rtol=1e-6)  # float32 levels
    np.testing.assert_allclose(y[1::2][:whole], bins.max(axis=1), rtol=1e-6)
    assert y.max() == 40.0
    assert preview.range_after() == (x[2_000:].min(), x[2_000:].max())
    preview.extend(x)  # nothing new: nothing changes
    assert preview.levels.view(0.0, preview.levels.end_s, PREVIEW_BINS)[1].size == y.size


def test_a_short_output_is_previewed_sample_for_sample():
    x = _series(3_000)
    preview = OutputPreview(x.size, 50.0, warmup=100)
    preview.extend(x[:1_500])
    preview.extend(x)
    t, y = preview.levels.view(0.0, preview.levels.end_s, PREVIEW_BINS)
    np.testing.assert_allclose(y, x, rtol=1e-6)
    np.testing.assert_allclose(t, np.arange(x.size) / 50.0)
