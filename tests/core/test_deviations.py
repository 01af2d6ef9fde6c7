"""MDEV, HDEV and TOTDEV against allantools on simulated gyro rates, and their defining properties."""

from __future__ import annotations

import allantools
import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.allan.deviations import DEVIATIONS, deviation
from vgyro_gui.errors import DataError

RATE_HZ = 50.0
REFERENCE = {"mdev": allantools.mdev, "hdev": allantools.ohdev, "totdev": allantools.totdev}


def _gyro(samples: int = 20_000, seed: int = 3) -> np.ndarray:
    """deg/s: white noise, a random-walk bias and a 0.05 deg/s offset."""
    rng = np.random.default_rng(seed)
    return 0.05 + rng.normal(0.0, 0.02, samples) + np.cumsum(rng.normal(0.0, 2e-5, samples))


@pytest.mark.parametrize("kind", ["mdev", "hdev", "totdev"])
@pytest.mark.parametrize("data_type", ["rate", "angle"])
def test_matches_allantools(kind, data_type):
    rate = _gyro()
    data = rate if data_type == "rate" else np.concatenate([[0.0], np.cumsum(rate)]) / RATE_HZ
    ours = deviation(data, RATE_HZ, kind, taus="octave", data_type=data_type)
    theirs_type = "freq" if data_type == "rate" else "phase"
    taus, devs, _, counts = REFERENCE[kind](data, rate=RATE_HZ, data_type=theirs_type, taus=ours.tau)
    np.testing.assert_allclose(taus, ours.tau)
    np.testing.assert_array_equal(counts, ours.n)
    np.testing.assert_allclose(ours.adev, devs, rtol=1e-9)
    assert ours.kind == kind


def test_adev_is_allan_deviation():
    rate = _gyro(4_000)
    ours = deviation(rate, RATE_HZ, "adev")
    np.testing.assert_array_equal(ours.adev, allan_deviation(rate, RATE_HZ).adev)
    assert ours.kind == "adev"


def test_white_rate_noise_levels():
    """White rate noise sigma: ADEV = sigma/sqrt(m); MDEV at m=1 equals ADEV; TOTDEV ~ ADEV; HDEV ~ ADEV."""
    rng = np.random.default_rng(7)
    rate = rng.normal(0.0, 1.0, 200_000)
    adev = deviation(rate, 1.0, "adev", taus=np.array([1.0, 8.0]), confidence=False).adev
    mdev = deviation(rate, 1.0, "mdev", taus=np.array([1.0]), confidence=False).adev
    hdev = deviation(rate, 1.0, "hdev", taus=np.array([1.0, 8.0]), confidence=False).adev
    tot = deviation(rate, 1.0, "totdev", taus=np.array([1.0, 8.0]), confidence=False).adev
    assert mdev[0] == pytest.approx(adev[0], rel=1e-3)
    np.testing.assert_allclose(hdev, adev, rtol=0.02)
    np.testing.assert_allclose(tot, adev, rtol=0.02)
    np.testing.assert_allclose(adev, [1.0, 1.0 / np.sqrt(8.0)], rtol=0.02)


def test_hadamard_is_blind_to_a_rate_ramp():
    rate = _gyro(8_000)
    ramp = rate + 1e-3 * np.arange(rate.size) / RATE_HZ  # deg/s^2 drift
    for kind, blind in (("hdev", True), ("adev", False), ("mdev", False)):
        plain = deviation(rate, RATE_HZ, kind, confidence=False).adev
        ramped = deviation(ramp, RATE_HZ, kind, confidence=False).adev
        if blind:
            np.testing.assert_allclose(ramped, plain, rtol=1e-7)
        else:
            assert ramped[-1] > 2.0 * plain[-1]


def test_grids_and_limits():
    rate = _gyro(4_096)
    assert deviation(rate, 1.0, "mdev", confidence=False).m[-1] == 1024  # n // 4
    assert deviation(rate, 1.0, "totdev", confidence=False).m[-1] == 2048  # n // 2, as Stable32
    with pytest.raises(DataError, match="too long for the modified Allan deviation"):
        deviation(rate, 1.0, "mdev", taus=np.array([2000.0]))
    with pytest.raises(DataError, match="unknown deviation 'xdev'"):
        deviation(rate, 1.0, "xdev")
    assert set(DEVIATIONS) == {"adev", "mdev", "hdev", "totdev"}


@pytest.mark.parametrize("kind", ["mdev", "hdev", "totdev"])
def test_bounds_and_progress(kind):
    seen = []
    result = deviation(_gyro(6_000), RATE_HZ, kind, progress=seen.append)
    assert seen[-1] == 1.0 and len(seen) == result.m.size
    assert np.all(result.lo < result.adev) and np.all(result.adev < result.hi)
    assert np.all(np.diff(result.edf[:-3]) < 0)  # fewer degrees of freedom at longer taus


def test_long_record_precision_with_a_drift():
    """A large drift and offset: MDEV agrees with a float128-free direct sum on a short slice."""
    rng = np.random.default_rng(11)
    rate = 100.0 + 1e-3 * np.arange(50_000) + rng.normal(0.0, 0.01, 50_000)
    ours = deviation(rate, 1.0, "mdev", taus=np.array([1.0, 64.0]), confidence=False).adev
    x = np.concatenate([[0.0], np.cumsum(rate - rate.mean())])
    for value, m in zip(ours, (1, 64)):
        d2 = x[2 * m :] - 2 * x[m:-m] + x[: -2 * m]
        s = np.convolve(d2, np.ones(m), mode="valid")
        assert value == pytest.approx(np.sqrt(np.sum(s**2) / (2 * m**4 * s.size)), rel=1e-9)
