"""Drift correlation (the paper's Table 2) and the covariance helpers of the Kalman filters."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.correlation import (
    arw_covariance_per_sample,
    correlation_matrix,
    covariance_from_correlation,
    rrw_covariance_per_step,
)
from vgyro_gui.errors import DataError


def test_correlation_of_correlated_white_noise_with_a_trend():
    rng = np.random.default_rng(0)
    rho = np.array([[1.0, 0.6, -0.3], [0.6, 1.0, 0.1], [-0.3, 0.1, 1.0]])
    x = rng.standard_normal((50_000, 3)) @ np.linalg.cholesky(rho).T
    t = np.linspace(0.0, 1.0, 50_000)[:, None]
    trend = np.array([5.0, -3.0, 2.0]) * t**3 + np.array([1.0, 2.0, 3.0]) * t
    got = correlation_matrix(x + trend)  # the cubic detrend removes the trend
    assert got == pytest.approx(rho, abs=0.015)
    assert not np.allclose(correlation_matrix(x + trend, detrend_order=None), rho, atol=0.05)


def test_constant_gyro_has_zero_correlation():
    x = np.column_stack([np.random.default_rng(1).standard_normal(100), np.full(100, 2.0)])
    assert correlation_matrix(x, detrend_order=0).tolist() == [[1.0, 0.0], [0.0, 1.0]]


def test_covariance_and_per_sample_conversions():
    rho = np.array([[1.0, 0.5], [0.5, 1.0]])
    assert covariance_from_correlation(np.array([2.0, 3.0]), rho).tolist() == [[4.0, 3.0], [3.0, 9.0]]
    # ARW N = 0.6 deg/h^0.5 at 100 Hz: sigma per sample = 0.01 deg/s^0.5 * sqrt(100) = 0.1 deg/s
    assert arw_covariance_per_sample(np.array([0.6, 0.6]), 100.0, rho)[0, 0] == pytest.approx(0.01)
    # RRW K = 3600^1.5 deg/h^1.5 = 1 deg/s^1.5: increment variance 1 * T = 0.01 (deg/s)^2
    assert rrw_covariance_per_step(np.array([3600.0**1.5] * 2), 100.0, rho)[0, 1] == pytest.approx(0.005)
    with pytest.raises(DataError):
        covariance_from_correlation(np.array([1.0]), rho)


def test_the_correlation_uses_the_samples_every_gyro_has():
    rng = np.random.default_rng(9)
    common = rng.normal(size=20_000)
    data = np.column_stack([common + rng.normal(size=20_000), common + rng.normal(size=20_000)])
    holey = data.copy()
    holey[100:400, 0] = np.nan  # one gyro's gap
    holey[5_000, 1] = np.nan
    keep = ~np.isnan(holey).any(axis=1)
    np.testing.assert_allclose(correlation_matrix(holey), correlation_matrix(data[keep]))
    assert correlation_matrix(holey)[0, 1] == pytest.approx(0.5, abs=0.02)
