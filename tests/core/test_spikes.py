"""The spike detector: finds isolated outliers, quiet on Gaussian noise and on real quantized data."""

from __future__ import annotations

import csv
import itertools
from pathlib import Path

import numpy as np
import pytest
from scipy.ndimage import rank_filter
from scipy.signal import lfilter

from vgyro_gui.core.spikes import (
    WINDOW,
    find_spikes,
    median,
    middle_pair,
    neighbour_median,
    sort_five,
)

MIMU = Path(__file__).resolve().parents[2].parent / "shared" / "realdata" / "mimu4444"
PACKET = 106  # MIMU4444 frame: 0xAA, counter, size, time, 8 x 6 int16 big-endian, byte-sum checksum


def test_neighbour_median_leaves_the_sample_out():
    x = np.random.default_rng(0).normal(size=200)
    windows = np.lib.stride_tricks.sliding_window_view(x, 11)
    expected = np.median(np.delete(windows, 5, axis=1), axis=1)
    np.testing.assert_allclose(neighbour_median(x)[5:-5], expected)


def test_the_min_max_network_picks_the_middle_pair_of_any_ten_values():
    """The 0-1 principle: a network of minima and maxima that gives the 5th + 6th smallest for every
    input of 0s and 1s (all 1024) does so for every input."""
    bits = np.array(list(itertools.product((0.0, 1.0), repeat=10))).T.copy()  # 10 lines x 1024
    ranked = np.sort(bits, axis=0)
    halves = [list(bits[:5]), list(bits[5:])]  # worked on in place
    for half in halves:
        sort_five(half, np.empty(bits.shape[1]))
    out = np.empty(bits.shape[1])
    middle_pair(halves[0], halves[1], out, np.empty(bits.shape[1]))
    assert np.array_equal(out, ranked[4] + ranked[5])


def test_neighbour_median_equals_the_rank_filter_version_bit_for_bit():
    """The same numbers as from three rank filters of the full window (ranks h-1, h, h+1), with
    ties (quantized data), at the ends and across chunk boundaries."""
    rng = np.random.default_rng(5)
    h = WINDOW // 2
    for x in (rng.normal(size=20_000), np.round(rng.normal(size=20_000) * 0.7), rng.normal(size=12)):
        low, mid, high = (rank_filter(x, r, size=WINDOW, mode="nearest") for r in (h - 1, h, h + 1))
        expected = np.where(x < mid, mid + high, np.where(x > mid, low + mid, low + high)) / 2.0
        assert np.array_equal(neighbour_median(x), expected)


def test_the_bracketed_median_is_numpys():
    rng = np.random.default_rng(6)
    cases = (
        np.abs(rng.normal(size=200_000)),  # even
        np.abs(rng.normal(size=200_001)),  # odd
        np.round(np.abs(rng.normal(size=100_001)) * 2),  # ties: quantized residuals
        np.sort(rng.normal(size=100_000))[::-1].copy(),  # ordered: the subsample still brackets
        np.zeros(50_000),
        np.abs(rng.normal(size=999)),  # short: numpy's own
    )
    for values in cases:
        assert median(values) == float(np.median(values))


def test_about_one_false_spike_per_million_gaussian_samples():
    rng = np.random.default_rng(21)
    false = find_spikes(rng.normal(0.0, 0.05, (2_000_000, 1))).count
    assert false <= 4, f"{false} false spikes in 2e6 Gaussian samples"


def test_quiet_on_quantized_band_limited_noise():
    rng = np.random.default_rng(3)
    for sigma_lsb in (0.4, 1.0, 3.0):  # from mostly-constant output to a few steps of noise
        smooth = lfilter(np.ones(5) / 5**0.5, [1.0], rng.normal(0.0, sigma_lsb, 300_000))
        assert find_spikes(np.round(smooth)[:, None]).count == 0


def test_isolated_spikes_are_found_with_their_size_and_gyro():
    rng = np.random.default_rng(4)
    data = rng.normal(0.0, 0.06, (100_000, 2))
    rows = rng.choice(100_000, 12, replace=False)
    data[rows, 1] += rng.choice([-1, 1], 12) * rng.uniform(2.0, 50.0, 12)
    spikes = find_spikes(data)
    assert spikes.count == 12 and set(spikes.rows) == set(rows) and set(spikes.gyros) == {1}
    note = spikes.note(np.arange(100_000) / 100.0, ("a", "b"), removed=False)
    assert note.startswith("12 spikes") and "largest" in note and "kept as recorded" in note


def _mimu_gyros() -> np.ndarray:
    """The 24 gyro channels (deg/s) of the MIMU4444 stream, frames found by header and checksum."""
    raw = np.frombuffer((MIMU / "exp_1_data.bin").read_bytes(), dtype=np.uint8)
    sums = np.concatenate([[0], np.cumsum(raw, dtype=np.int64)])
    starts, i = [], 0
    while i + PACKET <= raw.size:
        total = (sums[i + 104] - sums[i]) % 65536
        if raw[i] == 0xAA and total == (int(raw[i + 104]) << 8 | int(raw[i + 105])):
            starts.append(i)
            i += PACKET
        else:
            i += 1
    frames = np.stack([raw[s + 8 : s + 104] for s in starts]).view(">i2").reshape(len(starts), 8, 6)
    return frames[:, :, 3:6].reshape(len(starts), 24).astype(float) / 16.4


def test_quiet_on_the_real_static_stretches_of_eight_mpu9150():
    if not MIMU.is_dir():
        pytest.skip(f"real data not found at {MIMU}")
    gyros = _mimu_gyros()
    with open(MIMU / "exp_1_static_segments.csv") as handle:
        segments = [(int(r["i_start"]), int(r["i_end"])) for r in csv.DictReader(handle)]
    flagged = sum(find_spikes(gyros[a:b]).count for a, b in segments)
    cells = sum((b - a) * 24 for a, b in segments)
    assert cells > 600_000 and flagged == 0


def test_quiet_on_band_limited_noise_and_still_finds_the_spikes_in_it():
    """A decimated or filtered output (a phone's gyro): the median of a smooth signal cuts its tops,
    the linear residual keeps the rule quiet; spikes of 1 to 3 samples are still found (runs of 4-5
    raise the neighbourhood's sigma, with or without the linear residual)."""
    from scipy.signal import butter, sosfilt

    rng = np.random.default_rng(8)
    sos = butter(4, 5.0, fs=100.0, output="sos")  # a 5 Hz output filter at 100 Hz
    data = np.round(sosfilt(sos, rng.normal(0.0, 1.0, (400_000, 3)), axis=0) / 0.02) * 0.02
    assert find_spikes(data).count <= 1e-4 * data.size
    rows = rng.choice(np.arange(100, 399_000, 1000), 30, replace=False)
    sigma = float(np.std(data))
    for k, row in enumerate(rows):
        data[row : row + 1 + k % 3, k % 3] += (15 + k) * sigma * (-1) ** k
    found = find_spikes(data)
    assert {int(r) for r in rows} <= set(found.rows.tolist())
    assert found.count <= sum(1 + k % 3 for k in range(30)) + 1e-4 * data.size
