"""Confidence intervals of the overlapping Allan, modified Allan and Hadamard deviations.

Equivalent degrees of freedom by Greenhall's algorithm (C. A. Greenhall and W. J. Riley, "Uncertainty
of stability variances based on finite differences", 35th PTTI, 2003), for the overlapping estimators
of difference order ``d`` (2: Allan, 3: Hadamard), unmodified (filter factor F = m) or modified
(F = 1), stride factor S = m, then chi-square bounds at 68.3 % (NIST SP 1065, Eq. 45), as Stable32
computes them.
"""

from __future__ import annotations

import math

import numpy as np

CONFIDENCE = 0.683
"""Two-sided confidence level of the bounds (Stable32's "Confidence Factor")."""

_J_MAX = 100

# Greenhall and Riley 2003, Table 1 (modified variances): (alpha, d) -> (a0, a1)
_TABLE1 = {
    (2, 2): (7.0 / 9.0, 1.0 / 2.0), (1, 2): (0.997, 0.616), (0, 2): (1.033, 0.607),
    (-1, 2): (1.048, 0.534), (-2, 2): (1.302, 0.535),
    (2, 3): (22.0 / 25.0, 2.0 / 3.0), (1, 3): (1.141, 0.843), (0, 3): (1.184, 0.848),
    (-1, 3): (1.180, 0.816), (-2, 3): (1.175, 0.777), (-3, 3): (1.194, 0.703), (-4, 3): (1.489, 0.702),
}  # fmt: skip
# Table 2 (unmodified variances): (alpha, d) -> (a0, a1)
_TABLE2 = {
    (1, 2): (790.0, 410.0), (0, 2): (2.0 / 3.0, 1.0 / 3.0), (-1, 2): (0.852, 0.375), (-2, 2): (1.079, 0.368),
    (1, 3): (9950.0, 6520.0), (0, 3): (7.0 / 9.0, 1.0 / 2.0), (-1, 3): (0.997, 0.617),
    (-2, 3): (1.033, 0.607), (-3, 3): (1.053, 0.553), (-4, 3): (1.302, 0.535),
}  # fmt: skip
# Table 3 (unmodified, alpha = 1): d -> (b0, b1)
_TABLE3 = {2: (15.23, 12.0), 3: (47.8, 40.0)}
# the binomial weights of the d-th difference, centre first: d = 2 -> (6, -4, 1), d = 3 -> (20, -15, 6, -1)
_WEIGHTS = {d: [(-1) ** k * math.comb(2 * d, d + k) for k in range(d + 1)] for d in (2, 3)}


def _sw(t: np.ndarray, alpha: int) -> np.ndarray:
    """Generalised autocovariance of the phase, Eq. 7 (its sign cancels out of the EDF)."""
    a = np.abs(t)
    if alpha % 2 == 0:  # alpha = 2, 0, -2, -4: |t|, |t|^3, |t|^5, |t|^7
        return a ** (3 - alpha)
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.where(a > 0.0, np.log(np.where(a > 0.0, a, 1.0)), 0.0)
    return a ** (3 - alpha) * logs  # alpha = 1, -1, -3: t^2 ln|t|, t^4 ln|t|, t^6 ln|t|


def _sx(t: np.ndarray, f: float, alpha: int) -> np.ndarray:
    """Eq. 8: the phase averaged over 1/F, F = inf meaning no averaging."""
    if math.isinf(f):
        return _sw(t, alpha + 2)
    return f * f * (2.0 * _sw(t, alpha) - _sw(t - 1.0 / f, alpha) - _sw(t + 1.0 / f, alpha))


def _sz(t: np.ndarray, f: float, alpha: int, d: int) -> np.ndarray:
    """Eq. 9: the autocovariance of the d-th difference."""
    weights = _WEIGHTS[d]
    total = weights[0] * _sx(t, f, alpha)
    for k, w in enumerate(weights[1:], start=1):
        total = total + w * (_sx(t - k, f, alpha) + _sx(t + k, f, alpha))
    return total


def _basic_sum(j: int, big_m: float, s: float, f: float, alpha: int, d: int) -> float:
    """Eq. 10, divided by ``sz(0)**2``."""
    lags = np.arange(1, j, dtype=float)
    sz0 = float(_sz(np.zeros(1), f, alpha, d)[0])
    inner = _sz(lags / s, f, alpha, d) / sz0
    last = float(_sz(np.array([j / s]), f, alpha, d)[0]) / sz0
    return 1.0 + (1.0 - j / big_m) * last**2 + 2.0 * float(np.sum((1.0 - lags / big_m) * inner**2))


def _inverse_edf_white_pm(big_m: float, r: float, d: int) -> float:
    """1/EDF for alpha = 2, unmodified, where the sums of Eq. 10 reduce to binomial coefficients (case 4)."""
    from scipy import special

    k_max = min(math.ceil(r) - 1, d)
    centre = special.comb(2 * d, d)
    total = sum(
        (1.0 if k == 0 else 2.0) * (1.0 - k / r) * (special.comb(2 * d, d + k) / centre) ** 2
        for k in range(k_max + 1)
    )
    return total / big_m


def _inverse_edf_modified(alpha: int, m: int, big_m: float, j: int, r: float, d: int) -> float:
    """1/EDF of a modified variance (F = 1), any alpha (Greenhall and Riley's case 1)."""
    if j <= _J_MAX:
        return _basic_sum(j, big_m, float(m), 1.0, alpha, d) / big_m
    if r > d + 1:
        a0, a1 = _TABLE1[(alpha, d)]
        return (a0 - a1 / r) / r
    return _basic_sum(_J_MAX, _J_MAX, _J_MAX / r, 1.0, alpha, d) / _J_MAX


def greenhall_edf(alpha: int, m: int, n_phase: int, d: int = 2, modified: bool = False) -> float:
    """Equivalent degrees of freedom of an overlapping variance of difference order ``d``.

    Parameters
    ----------
    alpha : int
        Noise type, -2 to 2 (Stable32's convention; -3 and -4 too for ``d = 3``).
    m : int
        Averaging factor.
    n_phase : int
        Number of phase (angle) points: rate samples + 1.
    d : {2, 3}
        Difference order: 2 for the Allan variances, 3 for the Hadamard variance.
    modified : bool
        True for the modified Allan variance (phase averaged over m samples, F = 1).

    Returns
    -------
    float
        The EDF, for chi-square bounds.
    """
    s = float(m)  # stride factor of the overlapping estimator
    f_factor = 1 if modified else m
    span = m // f_factor + d * m  # L = m/F + m d phase points per term
    big_m = 1.0 + math.floor(s * (n_phase - span) / m)  # the number of terms
    j = int(min(big_m, (d + 1) * s))
    r = big_m / s
    if modified:
        return 1.0 / _inverse_edf_modified(alpha, m, big_m, j, r, d)
    if alpha == 2:
        return 1.0 / _inverse_edf_white_pm(big_m, r, d)
    if alpha == 1:
        b0, b1 = _TABLE3[d]
        if j <= _J_MAX:
            inverse = _basic_sum(j, big_m, s, float(m), 1, d) / big_m
        elif r > d + 1:
            a0, a1 = _TABLE2[(1, d)]
            inverse = (a0 - a1 / r) / ((b0 + b1 * math.log(m)) ** 2 * r)
        else:
            m_prime = _J_MAX / r
            sz0 = float(_sz(np.zeros(1), m_prime, 1, d)[0])
            basic = _basic_sum(_J_MAX, _J_MAX, m_prime, m_prime, 1, d) * sz0**2
            inverse = basic / ((b0 + b1 * math.log(m)) ** 2 * _J_MAX)
        return 1.0 / inverse
    if j <= _J_MAX:
        f = float(m) if m * (d + 1) <= _J_MAX else math.inf
        inverse = _basic_sum(j, big_m, s, f, alpha, d) / big_m
    elif r > d + 1:
        a0, a1 = _TABLE2[(alpha, d)]
        inverse = (a0 - a1 / r) / r
    else:
        inverse = _basic_sum(_J_MAX, _J_MAX, _J_MAX / r, math.inf, alpha, d) / _J_MAX
    return 1.0 / inverse


def chi2_bounds(
    adev: np.ndarray, edf: np.ndarray, confidence: float = CONFIDENCE
) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of ``adev`` (any units) for ``edf`` degrees of freedom at ``confidence``."""
    from scipy import stats

    tail = (1.0 - confidence) / 2.0
    lower = adev * np.sqrt(edf / stats.chi2.ppf(1.0 - tail, edf))
    upper = adev * np.sqrt(edf / stats.chi2.ppf(tail, edf))
    return lower, upper
