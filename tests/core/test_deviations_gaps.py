"""Gap-tolerant MDEV and HDEV (window means over the samples present, as the ADEV), and the total
deviation's fallback to the longest gap-free stretch, with its note."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from vgyro_gui.core.allan.confidence import greenhall_edf
from vgyro_gui.core.allan.deviations import (
    _gapped_hvar_sum,
    _gapped_mvar_sum,
    _hvar_sum,
    _mvar_sum,
    deviation,
)
from vgyro_gui.core.allan.gapped import MIN_PRESENT, GappedPhase

RATE_HZ = 100.0


@pytest.fixture(scope="module")
def gyro() -> np.ndarray:
    """White rate noise plus a random-walk bias, deg/s (as tests/core/test_allan_gaps.py)."""
    rng = np.random.default_rng(7)
    return 0.3 + rng.normal(0.0, 0.01, 200_000) + np.cumsum(rng.normal(0.0, 2e-5, 200_000))


def _lose(data: np.ndarray, fraction: float, seed: int = 3) -> np.ndarray:
    lossy = data.copy()
    lossy[np.random.default_rng(seed).random(data.size) < fraction] = np.nan
    return lossy


def _direct(data: np.ndarray, m: int, kind: str) -> tuple[float, int]:
    """Written out: window means over the present samples; terms with an under-filled window out."""
    windows = sliding_window_view(data, m)
    present = np.sum(~np.isnan(windows), axis=1)
    means = np.nansum(windows, axis=1) / np.maximum(present, 1)
    good = present >= MIN_PRESENT * m
    if kind == "hdev":
        t = means[2 * m :] - 2.0 * means[m:-m] + means[: -2 * m]
        ok = good[2 * m :] & good[m:-m] & good[: -2 * m]
        return float(np.sqrt(np.sum(t[ok] ** 2) / (6.0 * ok.sum()))), int(ok.sum())
    d = means[m:] - means[:-m]
    terms = data.size - 3 * m + 2
    s = np.convolve(d, np.ones(m), mode="valid")[:terms]  # sum of m consecutive differences
    ok = sliding_window_view(good, 2 * m).all(axis=1)[:terms]  # all 2m windows of the term
    return float(np.sqrt(np.sum(s[ok] ** 2) / (2.0 * m * m * ok.sum()))), int(ok.sum())


def test_the_gap_route_on_complete_data_is_the_ordinary_estimator(gyro):
    phase = GappedPhase(gyro[:50_000])
    ordinary = np.concatenate([[0.0], np.cumsum(gyro[:50_000] - gyro[:50_000].mean())])
    for m in (1, 2, 16, 256, 4096):
        total, used = _gapped_mvar_sum(phase, m)
        assert used == ordinary.size - 3 * m + 1
        assert total == pytest.approx(_mvar_sum(ordinary, m) / m**2, rel=1e-9)
        total, used = _gapped_hvar_sum(phase, m)
        assert used == ordinary.size - 3 * m
        assert total == pytest.approx(_hvar_sum(ordinary, m) / m**2, rel=1e-9)


@pytest.mark.parametrize("kind", ["mdev", "hdev"])
@pytest.mark.parametrize(("loss", "tolerance"), [(0.001, 0.005), (0.01, 0.033)])
def test_random_losses_match_the_loss_free_deviation_at_every_tau(gyro, kind, loss, tolerance):
    """The ADEV's bounds (issue 13): within 0.5 % at 0.1 % loss, 3.3 % at 1 %."""
    whole = deviation(gyro, RATE_HZ, kind)
    lossy = deviation(_lose(gyro, loss), RATE_HZ, kind)
    assert np.array_equal(lossy.m, whole.m) and np.all(lossy.n <= whole.n) and lossy.n[0] < whole.n[0]
    worst = float(np.max(np.abs(lossy.adev / whole.adev - 1.0)))
    assert worst < tolerance, f"{kind} at {loss:.1%} loss: worst tau {worst:.2%} off"


@pytest.mark.parametrize("kind", ["mdev", "hdev"])
def test_matches_a_direct_estimate_and_its_counts(gyro, kind):
    data = _lose(gyro[:20_000], 0.01)
    data[5_000:5_300] = np.nan  # and a 3 s burst
    result = deviation(data, RATE_HZ, kind, confidence=False)
    for m, n, value in zip(result.m.tolist()[:9], result.n, result.adev):
        expected, terms = _direct(data, m, kind)
        assert n == terms
        assert value == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("kind", ["mdev", "hdev"])
@pytest.mark.parametrize("chunk", [8, 64])
def test_chunk_by_chunk_gives_the_direct_estimate(gyro, monkeypatch, kind, chunk):
    """Chunks shorter and longer than m, as on long records: the carried running sum (MDEV) and
    the blocks of window means meet at the chunk edges without a seam."""
    import vgyro_gui.core.allan.deviations as deviations
    import vgyro_gui.core.allan.gapped as gapped

    monkeypatch.setattr(deviations, "_CHUNK", chunk)
    monkeypatch.setattr(gapped, "_CHUNK", chunk)
    data = _lose(gyro[:4_000], 0.02)
    data[1_000:1_150] = np.nan
    result = deviation(data, RATE_HZ, kind, confidence=False)
    for m, n, value in zip(result.m.tolist(), result.n, result.adev):
        expected, terms = _direct(data, m, kind)
        assert n == terms and value == pytest.approx(expected, rel=1e-10)


def test_edf_follows_the_terms_used(gyro):
    data = gyro.copy()
    data[50_000:80_000] = np.nan  # 15 % missing in one burst
    for kind, d, modified, extra in (("mdev", 2, True, -1), ("hdev", 3, False, 0)):
        result = deviation(data, RATE_HZ, kind)
        for m, n, alpha, edf in zip(result.m.tolist(), result.n.tolist(), result.alpha, result.edf):
            expected = greenhall_edf(int(alpha), m, n + 3 * m + extra, d=d, modified=modified)
            assert edf == pytest.approx(expected)


def test_total_deviation_with_gaps_uses_the_longest_stretch_and_says_so(gyro):
    data = gyro[:30_000].copy()
    data[[1_000, 9_000, 21_000]] = np.nan  # the longest stretch: samples 9001 .. 20999
    result = deviation(data, RATE_HZ, "totdev")
    alone = deviation(gyro[9_001:21_000], RATE_HZ, "totdev")
    assert np.array_equal(result.adev, alone.adev) and np.array_equal(result.n, alone.n)
    assert "longest gap-free stretch" in result.note and "11,999 of 29,997 samples" in result.note
    assert deviation(gyro[:30_000], RATE_HZ, "totdev").note == ""
