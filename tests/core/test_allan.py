"""Unit tests of the overlapping Allan deviation: known noise, input forms, grids and bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import allan_deviation, tau_grid
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.errors import DataError

RATE_HZ = 100.0


@pytest.fixture(scope="module")
def white() -> np.ndarray:
    """2**16 samples of white rate noise, sigma 0.5 deg/s (an angle random walk)."""
    return np.random.default_rng(7).normal(0.0, 0.5, 2**16)


def test_white_noise_falls_as_one_over_sqrt_tau(white):
    result = allan_deviation(white, RATE_HZ, taus="octave")
    expected = 0.5 / np.sqrt(result.m)
    error = np.abs(result.adev / expected - 1.0)
    assert np.all(error[result.m <= 32] < 0.05)
    assert np.all(error < 1.5 * (result.hi - result.lo) / result.adev)  # within 3 sigma everywhere
    # the 68.3 % bounds hold the true value on most taus, and widen as the terms get fewer
    inside = (result.lo <= expected) & (expected <= result.hi)
    assert inside.mean() >= 0.6
    width = (result.hi - result.lo) / result.adev
    assert width[-1] > 10 * width[0]
    assert np.mean(result.alpha == 0) >= 0.8  # white FM in Stable32's terms
    slope = np.polyfit(np.log(result.tau), np.log(result.adev), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.03)


def test_random_walk_rate_is_identified():
    walk = np.cumsum(np.random.default_rng(3).normal(0.0, 1e-3, 2**15))
    result = allan_deviation(walk, RATE_HZ, taus="octave")
    assert np.mean(result.alpha == -2) >= 0.8


@pytest.mark.parametrize("data_type", ["angle", "rate"])
def test_white_angle_noise_is_white_pm(data_type):
    angle = np.random.default_rng(5).normal(0.0, 1e-3, 2**14 + 1)  # deg: quantization-like
    data = angle if data_type == "angle" else np.diff(angle) * RATE_HZ
    result = allan_deviation(data, RATE_HZ, taus="octave", data_type=data_type)
    with_acf = result.m <= (2**14 // 30)
    assert np.mean(result.alpha[with_acf] == 2) >= 0.8
    slope = np.polyfit(np.log(result.tau[with_acf]), np.log(result.adev[with_acf]), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)


def test_angle_and_rate_input_agree(white):
    angle = np.concatenate(([0.0], np.cumsum(white) / RATE_HZ))  # deg, integrated rate
    from_rate = allan_deviation(white, RATE_HZ, taus="octave")
    from_angle = allan_deviation(angle, RATE_HZ, taus="octave", data_type="angle")
    np.testing.assert_array_equal(from_angle.m, from_rate.m)
    np.testing.assert_array_equal(from_angle.n, from_rate.n)
    np.testing.assert_allclose(from_angle.adev, from_rate.adev, rtol=1e-9)
    # Stable32 identifies rate (frequency) and angle (phase) data by different routes
    agree = from_angle.alpha == from_rate.alpha
    assert agree.mean() >= 0.8
    np.testing.assert_allclose(from_angle.lo[agree], from_rate.lo[agree], rtol=1e-9)
    np.testing.assert_allclose(from_angle.hi[agree], from_rate.hi[agree], rtol=1e-9)


def test_a_large_bias_costs_no_precision(white):
    plain = allan_deviation(white, RATE_HZ, confidence=False)
    biased = allan_deviation(white + 1e4, RATE_HZ, confidence=False)
    np.testing.assert_allclose(biased.adev, plain.adev, rtol=1e-9)


def test_matches_a_direct_evaluation(white):
    x = np.concatenate(([0.0], np.cumsum(white))) / RATE_HZ
    result = allan_deviation(white, RATE_HZ, taus=[0.03, 0.5, 7.0], confidence=False)
    for m, adev in zip(result.m, result.adev):
        second = x[2 * m :] - 2 * x[m:-m] + x[: -2 * m]
        assert adev == pytest.approx(np.sqrt(np.mean(second**2) / 2) / (m / RATE_HZ), rel=1e-10)


def test_tau_array_in_seconds(white):
    short = white[:2000]
    result = allan_deviation(short, RATE_HZ, taus=[1.0, 0.01, 0.052, 0.0101])
    np.testing.assert_array_equal(result.m, [1, 5, 100])  # rounded to m, sorted, duplicates merged
    np.testing.assert_allclose(result.tau, [0.01, 0.05, 1.0])
    every = allan_deviation(short, RATE_HZ, taus="all")
    assert every.m.tolist() == list(range(1, 501))
    for name in ("adev", "n", "alpha", "lo", "hi"):
        np.testing.assert_array_equal(getattr(result, name), getattr(every, name)[result.m - 1])
    np.testing.assert_array_equal(result.n, short.size + 1 - 2 * result.m)
    # up to half the record is allowed for explicit taus (one term in the sum)
    longest = allan_deviation(white, RATE_HZ, taus=[white.size / 2 / RATE_HZ])
    assert longest.n.tolist() == [1]
    assert longest.alpha is not None and np.isfinite(longest.hi).all()


def test_without_confidence_only_the_deviation(white):
    result = allan_deviation(white, RATE_HZ, confidence=False)
    assert result.alpha is None and result.lo is None and result.hi is None and result.edf is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.adev = None


@pytest.mark.parametrize(
    ("grid", "expected"),
    [
        ("octave", [1, 2, 4, 8, 16, 32, 64, 128]),
        ("decade", [1, 2, 4, 10, 20, 40, 100, 200]),
        ("log:4", [1, 2, 3, 6, 10, 18, 32, 56, 100, 178]),
        ("all", list(range(1, 251))),
    ],
)
def test_grids(grid, expected):
    np.testing.assert_array_equal(tau_grid(1000, RATE_HZ, grid), expected)


def test_log_grid_has_about_ten_points_per_decade():
    m = tau_grid(10**6, RATE_HZ, "log")
    assert m[0] == 1 and m[-1] <= 250_000
    assert 50 <= m.size <= 55  # 5.4 decades
    assert np.all(np.diff(m) > 0)


def test_progress_is_reported_per_tau_and_cancels(white):
    seen: list[float] = []
    result = allan_deviation(white, RATE_HZ, progress=seen.append)
    assert len(seen) == result.m.size and seen[-1] == 1.0 and seen == sorted(seen)

    def cancel(fraction: float) -> None:
        if fraction > 0.3:
            raise Cancelled

    with pytest.raises(Cancelled):
        allan_deviation(white, RATE_HZ, progress=cancel)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"data": [0.1, 0.2, 0.3]}, "at least 4 rate samples, got 3"),
        ({"data": [0.0, 0.1, 0.2, 0.3], "data_type": "angle"}, "at least 5 angle samples, got 4"),
        ({"data": [0.1, 0.2, np.inf, 0.3, 0.4, 0.5]}, "sample 2 is inf"),
        ({"data": [0.1, np.nan, 0.2, 0.3, 0.4], "data_type": "angle"}, "sample 1 is nan"),
        ({"data": [0.1, 0.2, np.nan, np.nan, 0.5]}, "got 3 .and 2 missing"),
        ({"data": [0.1, np.inf, 0.3, 0.4, 0.5]}, "sample 1 is inf"),
        ({"data": np.zeros((10, 2))}, "1-D"),
        ({"rate": 0.0}, "sample rate must be a positive number"),
        ({"rate": float("nan")}, "sample rate must be a positive number"),
        ({"taus": "weekly"}, "unknown tau grid 'weekly'"),
        ({"taus": []}, "non-empty"),
        ({"taus": [0.001]}, "shorter than one sample"),
        ({"taus": [1e6]}, "longer than half the record"),
        ({"data_type": "delta"}, "unknown data type 'delta'"),
    ],
)
def test_bad_input_raises_data_error(kwargs, message):
    arguments = {"data": np.random.default_rng(0).normal(size=100), "rate": RATE_HZ, **kwargs}
    with pytest.raises(DataError, match=message.replace("(", r"\(")):
        allan_deviation(**arguments)


def test_finite_samples_whose_sum_overflows_are_not_taken_for_gaps():
    # the gap check starts from the sum of the samples (not finite with a NaN or an infinity)
    with np.errstate(over="ignore", invalid="ignore"):  # the mean overflows too
        result = allan_deviation(np.full(16, 1e308), RATE_HZ, confidence=False)
    assert np.array_equal(result.n, 17 - 2 * result.m)
