"""The ARMA fit's exact likelihood and its maximum against statsmodels' ARIMA, the reference it replaced."""

from __future__ import annotations

import numpy as np
import pytest
from statsmodels.tsa.arima.model import ARIMA

from vgyro_gui.core.fusion.arma import ArmaFit, fit_mle
from vgyro_gui.core.fusion.arma_likelihood import (
    coefficients,
    log_likelihood,
    maximum_likelihood,
    unconstrained,
)

#: the paper's VG1 model (Eq. 19): m1 + m2 = 0.98188, near the unit root
PAPER = ArmaFit((0.66177, 0.32011), (0.62258,), 2.60829e-8, "given", (2, 1), 0.0, 0.0, True, True, "")


def _standardised(x: np.ndarray) -> np.ndarray:
    return (x - np.nanmean(x)) / np.nanstd(x)


def _statsmodels(z: np.ndarray, p: int, q: int) -> ARIMA:
    return ARIMA(z, order=(p, 0, q), trend="n", concentrate_scale=True)


@pytest.mark.parametrize(
    ("ar", "ma"),
    [((0.66177, 0.32011), (0.62258,)), ((0.5, 0.2), (0.3,)), ((0.9,), ()), ((0.4, -0.2, 0.1), (0.3, -0.2))],
)
@pytest.mark.parametrize("gaps", [False, True])
def test_the_likelihood_is_statsmodels_exact_one(ar, ma, gaps):
    """Any stationary, invertible model, with samples missing or not (statsmodels' filter switches to a
    steady gain once its covariance settles: the ~1e-10 relative left)."""
    z = _standardised(PAPER.simulate(16_384, seed=3))
    if gaps:
        z[100:120] = np.nan
        z[5000] = np.nan
    ours, sigma2 = log_likelihood(np.array(ar), np.array(ma), z)
    assert ours == pytest.approx(_statsmodels(z, len(ar), len(ma)).loglike(np.r_[ar, ma]), rel=1e-9)
    assert 0 < sigma2 < 1


def test_the_maximum_is_at_least_statsmodels_and_at_its_parameters():
    z = _standardised(PAPER.simulate(16_384, seed=3))
    reference = _statsmodels(z, 2, 1).fit([0.5, 0.2, 0.3], cov_type="none", low_memory=True)
    found = maximum_likelihood(z, np.array([0.5, 0.2]), np.array([0.3]), 50)
    assert found.loglik >= reference.llf - 1e-6
    np.testing.assert_allclose(found.ar, reference.arparams, atol=1e-4)
    np.testing.assert_allclose(found.ma, reference.maparams, atol=1e-4)
    assert found.sigma2 == pytest.approx(reference.scale, rel=1e-5)
    assert 20 <= found.evaluations <= 200


def test_every_unconstrained_value_is_a_stationary_polynomial_and_back():
    rng = np.random.default_rng(1)
    for order in (1, 2, 3):
        for _ in range(50):
            u = rng.normal(scale=3.0, size=order)
            phi = coefficients(u)
            roots = np.roots(np.r_[1.0, -phi][::-1])
            assert np.all(np.abs(roots) > 1.0)
            np.testing.assert_allclose(unconstrained(phi), u, rtol=1e-7, atol=1e-9)


def test_a_start_on_the_unit_circle_is_held_just_inside():
    """VG1's output is nearly a random walk: its reflected least-squares root may sit at |z| = 1 + 1e-6."""
    u = unconstrained(np.array([1.0]))
    assert np.isfinite(u).all() and abs(coefficients(u)[0]) < 1.0


def test_fit_mle_of_a_gyro_scale_series_equals_statsmodels():
    """The fusion's case: VG1-like output in deg/s (innovations ~1e-10 (deg/s)^2), the fit started from
    statsmodels' own start values and from the least-squares fit reach the same model."""
    x = PAPER.simulate(16_384, seed=7)
    z = _standardised(x)
    reference = _statsmodels(z, 2, 1).fit(cov_type="none", low_memory=True)
    fit = fit_mle(x, 2, 1)
    np.testing.assert_allclose(fit.ar, reference.arparams, atol=1e-3)
    np.testing.assert_allclose(fit.ma, reference.maparams, atol=1e-3)
    assert fit.sigma2 == pytest.approx(reference.scale * np.nanstd(x) ** 2, rel=1e-4)
    assert fit.method == "mle" and fit.stationary and fit.invertible
