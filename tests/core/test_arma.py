"""ARMA fits: the paper's least squares and statsmodels' likelihood recover known models."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from vgyro_gui.core.fusion import arma
from vgyro_gui.core.fusion.arma import ArmaFit, fit_arma, fit_ls, fit_mle, reflect_roots, select_order
from vgyro_gui.errors import DataError

PAPER = ArmaFit((0.66177, 0.32011), (0.62258,), 2.60829e-8, "given", (2, 1), 0.0, 0.0, True, True, "")


def test_ls_recovers_the_papers_arma21():
    """m1 + m2 = 0.98188 is near the unit root, so m1 and m2 trade off; their sum and r1 are sharp."""
    estimates = np.array([(*fit.ar, *fit.ma, fit.sigma2) for fit in
                          (fit_ls(PAPER.simulate(90_000, seed=seed)) for seed in range(4))])  # fmt: skip
    m1, m2, r1, sigma2 = estimates.mean(axis=0)
    assert abs(m1 + m2 - 0.98188) < 0.005
    assert abs(m1 - 0.66177) < 0.05 and abs(m2 - 0.32011) < 0.05
    assert abs(r1 - 0.62258) < 0.04
    assert abs(sigma2 / 2.60829e-8 - 1) < 0.02


def _lstsq_two_stage(x: np.ndarray, p: int, q: int, h: int = 20) -> np.ndarray:
    """The textbook two-stage regression with explicit lag matrices and QR least squares, over the
    stretches of ``x`` between NaN (those of at least 4 (h + p + q) samples), their rows stacked."""
    finite = np.isfinite(x)
    edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
    stretches = [x[a:b] for a, b in zip(edges[::2], edges[1::2]) if b - a >= 4 * (h + p + q)]
    mean = np.concatenate(stretches).mean()
    stretches = [s - mean for s in stretches]

    def lags(series, first, count):
        return np.column_stack([series[first - j : series.size - j] for j in range(1, count + 1)])

    long_ar = np.linalg.lstsq(np.vstack([lags(s, h, h) for s in stretches]),
                              np.concatenate([s[h:] for s in stretches]), rcond=None)[0]  # fmt: skip
    start = h + max(p, q)
    rows, targets = [], []
    for s in stretches:
        eps = np.zeros(s.size)
        eps[h:] = s[h:] - lags(s, h, h) @ long_ar
        rows.append(np.hstack([lags(s, start, p)] + ([lags(eps, start, q)] if q else [])))
        targets.append(s[start:])
    return np.linalg.lstsq(np.vstack(rows), np.concatenate(targets), rcond=None)[0]


@pytest.mark.parametrize("order", [(2, 1), (1, 2), (3, 0)])
def test_ls_normal_equations_equal_the_qr_least_squares(order):
    """The paper's near-unit-root model (m1 + m2 = 0.98188) is the ill-conditioned case."""
    x = PAPER.simulate(6000, seed=11)
    fit = fit_ls(x, *order)
    np.testing.assert_allclose(np.r_[fit.ar, fit.ma], _lstsq_two_stage(x, *order), rtol=1e-8, atol=1e-10)


def test_ls_over_many_gaps_equals_the_qr_least_squares_of_the_stretches():
    """Stretches of 40 to 3,000 samples (the shortest left out, the others in groups of several
    lengths, fitted all at once) give the estimates of the textbook regression stacking every
    stretch's rows, and the variance of the exact residuals of every stretch."""
    rng = np.random.default_rng(12)
    x = PAPER.simulate(60_000, seed=12)
    gapped = x.copy()
    cut = np.cumsum(rng.integers(40, 3000, size=60))
    gapped[cut[cut < x.size - 2]] = np.nan
    gapped[cut[cut < x.size - 2] + 1] = np.nan  # gaps of 1 and 2 rows
    gapped[rng.choice(cut[cut < x.size - 2], 10) + 1] = np.nan
    fit = fit_ls(gapped, 2, 1)
    np.testing.assert_allclose(np.r_[fit.ar, fit.ma], _lstsq_two_stage(gapped, 2, 1), rtol=1e-8, atol=1e-10)
    finite = np.isfinite(gapped)
    edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
    kept = [gapped[a:b] for a, b in zip(edges[::2], edges[1::2]) if b - a >= 4 * (20 + 3)]
    assert len(kept) < len(edges) // 2  # some stretches were too short
    assert fit.mean == pytest.approx(np.concatenate(kept).mean(), rel=1e-12)
    residuals = np.concatenate([fit.residuals(s)[20:] for s in kept])
    assert fit.sigma2 == pytest.approx(np.mean(residuals**2), rel=1e-10)


def test_ls_recovers_a_well_conditioned_model_tightly():
    truth = ArmaFit((0.5, -0.3), (0.4,), 1.0, "given", (2, 1), 0.0, 0.0, True, True, "")
    fit = fit_ls(truth.simulate(50_000, seed=7) + 3.0)
    np.testing.assert_allclose(fit.ar, truth.ar, atol=0.02)
    np.testing.assert_allclose(fit.ma, truth.ma, atol=0.02)
    assert fit.mean == pytest.approx(3.0, abs=0.05)
    assert fit.stationary and fit.invertible and fit.method == "ls"
    assert "stationary and invertible" in fit.message


def test_mle_agrees_with_ls_and_the_sign_convention():
    truth = ArmaFit((0.5, -0.3), (0.4,), 1.0, "given", (2, 1), 0.0, 0.0, True, True, "")
    x = truth.simulate(4000, seed=3)
    mle, ls = fit_mle(x), fit_ls(x)
    assert mle.method == "mle"
    np.testing.assert_allclose(mle.ar, truth.ar, atol=0.06)
    np.testing.assert_allclose(mle.ma, truth.ma, atol=0.06)
    np.testing.assert_allclose(ls.ar, mle.ar, atol=0.05)
    np.testing.assert_allclose(ls.ma, mle.ma, atol=0.05)


def test_mle_does_not_depend_on_the_data_units():
    """VG1's output in deg/s has innovations of ~1e-10 (deg/s)^2, where statsmodels' Kalman filter took
    its covariance for converged from the first steps (an absolute 1e-19 tolerance): the fit in those
    units stopped short of the optimum. The same series in any unit gives the same model now."""
    truth = ArmaFit((0.98, 0.0195), (-0.55,), 1.0, "given", (2, 1), 0.0, 0.0, True, True, "")
    x = truth.simulate(8192, seed=11)
    unit, small = fit_mle(x, 2, 1), fit_mle(x * 1e-5, 2, 1)
    np.testing.assert_allclose(small.ar, unit.ar, atol=1e-4)
    np.testing.assert_allclose(small.ma, unit.ma, atol=1e-4)
    assert small.sigma2 == pytest.approx(unit.sigma2 * 1e-10, rel=1e-3)
    # the log-likelihood of x * c is that of x minus n log c (the density's change of variable)
    assert small.aic == pytest.approx(unit.aic - 2 * 8192 * np.log(1e5), abs=0.1)


def test_order_selection_prefers_the_true_order():
    truth = ArmaFit((0.6,), (), 1.0, "given", (1, 0), 0.0, 0.0, True, True, "")
    best, scores = select_order(truth.simulate(20_000, seed=5), criterion="bic")
    assert best.order == (1, 0)
    assert len(scores) == 11 and min(scores.values()) == pytest.approx(best.bic)


def test_non_stationary_least_squares_falls_back_to_likelihood():
    """A slowly explosive series gives an LS AR root inside the unit circle; the fit falls back."""
    walk = lfilter([1.0], [1.0, -1.002], np.random.default_rng(0).normal(size=3000))
    ls = fit_ls(walk, 2, 1)
    fit = fit_arma(walk, (2, 1), "ls")
    assert not ls.stationary and "not stationary" in ls.message
    assert fit.method == "mle" and fit.stationary and fit.invertible
    assert "maximum-likelihood fit is used instead" in fit.message


def _unit_root_walk(seed: int) -> np.ndarray:
    """A random walk with an MA(1) step: the LS AR root lands on either side of the unit circle."""
    return lfilter([1.0, -0.5], [1.0, -1.0], np.random.default_rng(seed).normal(size=5000))


def test_reflect_roots_moves_only_roots_inside_and_keeps_the_ma_autocovariance():
    poly, moved = reflect_roots(np.array([1.0, -2.5, 1.0]))  # roots 0.5 and 2
    np.testing.assert_allclose(sorted(np.abs(np.roots(poly[::-1]))), [2.0, 2.0])
    np.testing.assert_allclose(moved, [0.5])
    same, none = reflect_roots(np.array([1.0, -0.5]))
    np.testing.assert_array_equal(same, [1.0, -0.5])
    assert none.size == 0
    # MA(1) with theta = 2 and sigma2 = 1 has the autocovariance of theta = 1/2 with sigma2 = 4
    flipped, _ = reflect_roots(np.array([1.0, 2.0]))
    np.testing.assert_allclose(flipped, [1.0, 0.5])


def test_a_unit_root_ls_fit_is_reflected_when_that_fits_as_well():
    """Seed 5: the LS root is 2e-5 inside the unit circle; reflected it fits as well (LR test)."""
    x = _unit_root_walk(5)
    assert not fit_ls(x, 2, 1).stationary
    fit = fit_arma(x, (2, 1), "ls")
    assert fit.method == "ls" and fit.stationary and fit.invertible
    assert "reflected outside the unit circle" in fit.message and "kept" in fit.message
    assert sum(fit.ar) < 1.0


def test_a_reflection_that_fits_worse_falls_back_to_likelihood(monkeypatch):
    """Seed 28: the reflected root fits significantly worse (LR 8.4 > 3.84): the MLE is used, on the
    middle of the series when it is longer than the fallback's sample (made shorter here)."""
    monkeypatch.setattr(arma, "MLE_FALLBACK_SAMPLES", 4096)
    fit = fit_arma(_unit_root_walk(28), (2, 1), "ls")
    assert fit.method == "mle" and fit.stationary and fit.invertible
    assert "rejected" in fit.message and "maximum-likelihood fit is used instead" in fit.message


def test_model_helpers():
    x = PAPER.simulate(5000, seed=1)
    assert x.shape == (5000,)
    prediction = PAPER.one_step_prediction(x)
    # The prediction error is the innovation: its variance is sigma2, far below the series' variance.
    assert np.var(x[100:] - prediction[100:]) == pytest.approx(2.60829e-8, rel=0.1)
    acf = PAPER.acf(50)
    assert acf[0] == 1.0 and 0.9 < acf[1] < 1.0
    np.testing.assert_allclose(np.corrcoef(x[:-1], x[1:])[0, 1], acf[1], atol=0.05)


def test_bad_input():
    with pytest.raises(DataError, match="too few"):
        fit_ls(np.zeros(50))
    with pytest.raises(DataError, match="infinite"):
        fit_ls(np.r_[np.zeros(5000), np.inf])  # NaN are gaps (tests/core/test_fusion_gaps.py); inf is not
    with pytest.raises(ValueError, match="method"):
        fit_arma(np.zeros(5000), method="yule")
