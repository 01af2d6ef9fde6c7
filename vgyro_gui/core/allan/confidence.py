"""Confidence intervals of the overlapping Allan deviation.

Equivalent degrees of freedom by Greenhall's algorithm (C. A. Greenhall and W. J. Riley, "Uncertainty
of stability variances based on finite differences", 35th PTTI, 2003), for the unmodified, overlapping
Allan variance (difference order d = 2, filter factor F = m, stride factor S = m), then chi-square
bounds at 68.3 % (NIST SP 1065, Eq. 45), as Stable32 computes them.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special, stats

CONFIDENCE = 0.683
"""Two-sided confidence level of the bounds (Stable32's "Confidence Factor")."""

_D = 2  # second differences: the Allan variance
_J_MAX = 100

# Greenhall and Riley 2003, Table 2 (unmodified variances, d = 2): alpha -> (a0, a1)
_TABLE2 = {1: (790.0, 410.0), 0: (2.0 / 3.0, 1.0 / 3.0), -1: (0.852, 0.375), -2: (1.079, 0.368)}
# Table 3 (alpha = 1, d = 2): (b0, b1)
_TABLE3 = (15.23, 12.0)


def _sw(t: np.ndarray, alpha: int) -> np.ndarray:
    """Generalised autocovariance of the phase, Eq. 7 (its sign cancels out of the EDF)."""
    a = np.abs(t)
    if alpha % 2 == 0:  # alpha = 2, 0, -2: |t|, |t|^3, |t|^5
        return a ** (3 - alpha)
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.where(a > 0.0, np.log(np.where(a > 0.0, a, 1.0)), 0.0)
    return a ** (3 - alpha) * logs  # alpha = 1, -1: t^2 ln|t|, t^4 ln|t|


def _sx(t: np.ndarray, f: float, alpha: int) -> np.ndarray:
    """Eq. 8: the phase averaged over 1/F, F = inf meaning no averaging."""
    if math.isinf(f):
        return _sw(t, alpha + 2)
    return f * f * (2.0 * _sw(t, alpha) - _sw(t - 1.0 / f, alpha) - _sw(t + 1.0 / f, alpha))


def _sz(t: np.ndarray, f: float, alpha: int) -> np.ndarray:
    """Eq. 9 for d = 2: the second difference's autocovariance."""
    return (
        6.0 * _sx(t, f, alpha)
        - 4.0 * (_sx(t - 1.0, f, alpha) + _sx(t + 1.0, f, alpha))
        + _sx(t - 2.0, f, alpha)
        + _sx(t + 2.0, f, alpha)
    )


def _basic_sum(j: int, big_m: float, s: float, f: float, alpha: int) -> float:
    """Eq. 10, divided by ``sz(0)**2``."""
    lags = np.arange(1, j, dtype=float)
    sz0 = float(_sz(np.zeros(1), f, alpha)[0])
    inner = _sz(lags / s, f, alpha) / sz0
    last = float(_sz(np.array([j / s]), f, alpha)[0]) / sz0
    return 1.0 + (1.0 - j / big_m) * last**2 + 2.0 * float(np.sum((1.0 - lags / big_m) * inner**2))


def _inverse_edf_white_pm(big_m: float, r: float) -> float:
    """1/EDF for alpha = 2, where the sums of Eq. 10 reduce to binomial coefficients (case 4)."""
    k_max = min(math.ceil(r) - 1, _D)
    centre = special.comb(2 * _D, _D)
    total = sum(
        (1.0 if k == 0 else 2.0) * (1.0 - k / r) * (special.comb(2 * _D, _D + k) / centre) ** 2
        for k in range(k_max + 1)
    )
    return total / big_m


def greenhall_edf(alpha: int, m: int, n_phase: int) -> float:
    """Equivalent degrees of freedom of the overlapping Allan variance.

    Parameters
    ----------
    alpha : int
        Noise type, -2 to 2 (Stable32's convention).
    m : int
        Averaging factor.
    n_phase : int
        Number of phase (angle) points: rate samples + 1.

    Returns
    -------
    float
        The EDF, for chi-square bounds.
    """
    s = float(m)  # stride factor of the overlapping estimator
    span = 1 + _D * m  # L = m/F + m d phase points per term, F = m
    big_m = 1.0 + math.floor(s * (n_phase - span) / m)  # the number of terms
    j = int(min(big_m, (_D + 1) * s))
    r = big_m / s
    if alpha == 2:
        return 1.0 / _inverse_edf_white_pm(big_m, r)
    if alpha == 1:
        b0, b1 = _TABLE3
        if j <= _J_MAX:
            inverse = _basic_sum(j, big_m, s, float(m), 1) / big_m
        elif r > _D + 1:
            a0, a1 = _TABLE2[1]
            inverse = (a0 - a1 / r) / ((b0 + b1 * math.log(m)) ** 2 * r)
        else:
            m_prime = _J_MAX / r
            sz0 = float(_sz(np.zeros(1), m_prime, 1)[0])
            basic = _basic_sum(_J_MAX, _J_MAX, m_prime, m_prime, 1) * sz0**2
            inverse = basic / ((b0 + b1 * math.log(m)) ** 2 * _J_MAX)
        return 1.0 / inverse
    if j <= _J_MAX:
        f = float(m) if m * (_D + 1) <= _J_MAX else math.inf
        inverse = _basic_sum(j, big_m, s, f, alpha) / big_m
    elif r > _D + 1:
        a0, a1 = _TABLE2[alpha]
        inverse = (a0 - a1 / r) / r
    else:
        inverse = _basic_sum(_J_MAX, _J_MAX, _J_MAX / r, math.inf, alpha) / _J_MAX
    return 1.0 / inverse


def chi2_bounds(
    adev: np.ndarray, edf: np.ndarray, confidence: float = CONFIDENCE
) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of ``adev`` (any units) for ``edf`` degrees of freedom at ``confidence``."""
    tail = (1.0 - confidence) / 2.0
    lower = adev * np.sqrt(edf / stats.chi2.ppf(1.0 - tail, edf))
    upper = adev * np.sqrt(edf / stats.chi2.ppf(tail, edf))
    return lower, upper
