"""Gap-tolerant overlapping Allan deviation: NaN samples are missing terms, not the end of the data."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from vgyro_gui.core.allan.confidence import greenhall_edf
from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.allan.gapped import MIN_PRESENT, GappedPhase

RATE_HZ = 100.0
SAMPLES = 200_000


@pytest.fixture(scope="module")
def gyro() -> np.ndarray:
    """White rate noise plus a random-walk bias, deg/s."""
    rng = np.random.default_rng(7)
    return 0.3 + rng.normal(0.0, 0.01, SAMPLES) + np.cumsum(rng.normal(0.0, 2e-5, SAMPLES))


def _lose(data: np.ndarray, fraction: float, seed: int = 3) -> np.ndarray:
    lossy = data.copy()
    lossy[np.random.default_rng(seed).random(data.size) < fraction] = np.nan
    return lossy


def _direct(data: np.ndarray, m: int) -> tuple[float, int]:
    """Stable32's way, written out: every overlapping pair of m-sample windows, each averaged over
    its present samples; pairs with a window less than MIN_PRESENT full are left out."""
    windows = sliding_window_view(data, m)
    present = np.sum(~np.isnan(windows), axis=1)
    means = np.nansum(windows, axis=1) / np.maximum(present, 1)
    first, second = means[:-m], means[m:]
    ok = (present[:-m] >= MIN_PRESENT * m) & (present[m:] >= MIN_PRESENT * m)
    return float(np.sqrt(np.mean((second[ok] - first[ok]) ** 2) / 2.0)), int(ok.sum())


def test_the_gap_route_on_data_without_gaps_is_the_ordinary_estimator(gyro):
    ordinary = allan_deviation(gyro, RATE_HZ, taus="octave")
    # the gap route, forced on complete data: every window full, term by term the same sum
    phase = GappedPhase(gyro)
    for m, n, adev in zip(ordinary.m.tolist(), ordinary.n.tolist(), ordinary.adev):
        total, used = phase.sum_of_squares(m)
        assert used == n
        assert np.sqrt(total / (2.0 * m * m * used)) == pytest.approx(adev, rel=1e-12)
    # and allan_deviation itself keeps the ordinary path: the very same numbers
    again = allan_deviation(gyro.copy(), RATE_HZ, taus="octave")
    assert np.array_equal(again.adev, ordinary.adev) and np.array_equal(again.edf, ordinary.edf)


@pytest.mark.parametrize(("loss", "tolerance"), [(0.001, 0.005), (0.01, 0.033)])
def test_random_losses_match_the_loss_free_deviation_at_every_tau(gyro, loss, tolerance):
    whole = allan_deviation(gyro, RATE_HZ, taus="octave")
    lossy = allan_deviation(_lose(gyro, loss), RATE_HZ, taus="octave")
    assert np.array_equal(lossy.m, whole.m)
    worst = float(np.max(np.abs(lossy.adev / whole.adev - 1.0)))
    assert worst < tolerance, f"{loss:.1%} loss: worst tau {worst:.2%} off"
    # at m = 1 exactly the differences touching a missing sample are skipped
    assert lossy.n[0] == int(np.sum(~np.isnan(_lose(gyro, loss)[:-1]) & ~np.isnan(_lose(gyro, loss)[1:])))


def test_matches_a_direct_estimate_from_window_averages_over_the_present_samples(gyro):
    data = _lose(gyro[:30_000], 0.01)
    data[5_000:5_300] = np.nan  # and a 3 s burst
    result = allan_deviation(data, RATE_HZ, taus="octave", confidence=False)
    for m, n, adev in zip(result.m.tolist()[:10], result.n, result.adev):
        expected, terms = _direct(data, m)
        assert n == terms
        assert adev == pytest.approx(expected, rel=1e-10)


def test_counts_and_edf_follow_the_terms_used(gyro):
    data = gyro.copy()
    data[50_000:80_000] = np.nan  # 15 % missing in one 300 s burst
    result = allan_deviation(data, RATE_HZ, taus="octave")
    whole = allan_deviation(gyro, RATE_HZ, taus="octave")
    assert np.all(result.n < whole.n)
    for m, n, alpha, edf in zip(result.m, result.n, result.alpha, result.edf):
        assert edf == pytest.approx(greenhall_edf(int(alpha), int(m), int(n) + 2 * int(m)))
    # fewer terms, wider bounds
    same = result.alpha == whole.alpha
    assert np.all((result.hi / result.adev)[same] >= (whole.hi / whole.adev)[same])


def test_a_tau_without_a_usable_term_is_left_out():
    data = np.random.default_rng(1).normal(size=1_000)
    data[100:900] = np.nan  # 80 % missing: windows of m = 128 and up are never half full in pairs
    result = allan_deviation(data, RATE_HZ, taus="octave", confidence=False)
    assert result.m.max() < 128 and np.all(result.n > 0) and np.all(np.isfinite(result.adev))


@pytest.mark.parametrize("chunk", [8, 64])
def test_both_walks_through_the_windows_give_the_direct_estimate(gyro, monkeypatch, chunk):
    """Chunks shorter than m (walked in steps of m) and longer (contiguous), as on long records."""
    import vgyro_gui.core.allan.gapped as gapped

    monkeypatch.setattr(gapped, "_CHUNK", chunk)
    data = _lose(gyro[:5_000], 0.02)
    data[1_000:1_150] = np.nan
    result = allan_deviation(data, RATE_HZ, taus="octave", confidence=False)
    for m, n, adev in zip(result.m.tolist(), result.n, result.adev):
        expected, terms = _direct(data, m)
        assert n == terms and adev == pytest.approx(expected, rel=1e-10)
