"""Power-law noise identification for the Allan deviation, as Stable32 does it.

The noise type is given by ``alpha``, the exponent of the rate's power spectral density
``S_y(f) ~ f**alpha`` in Stable32's convention: 2 white PM (for a gyro: quantization), 1 flicker PM,
0 white FM (angle random walk), -1 flicker FM (bias instability), -2 random-walk FM (rate random walk).

Two methods, chosen by how many averaged points remain at the averaging factor ``m``:

- the lag-1 autocorrelation method (W. J. Riley and C. A. Greenhall, "Power law noise identification
  using the lag 1 autocorrelation", 18th EFTF, 2004), with at least :data:`MIN_POINTS_ACF` points;
- otherwise the B1 ratio (Barnes 1969; Howe, Beard, Greenhall and Riley 2000), which tells white,
  flicker and random-walk FM apart (0, -1, -2), as Stable32 reports on its reference data.

Every function works on ``phase``: the cumulative sum of the rate samples, ``phase[k] = sum(y[:k])``,
so ``len(phase) == len(y) + 1`` and the rate averaged over ``m`` samples is ``diff(phase[::m]) / m``.
Its units cancel out of every ratio used here.
"""

from __future__ import annotations

import math

import numpy as np

MIN_POINTS_ACF = 30
"""Fewest points (decimated phase or averaged rate) the lag-1 autocorrelation method is used with."""

ALPHA_MIN, ALPHA_MAX = -2, 2

_D_MAX = 2  # differences taken at most, for the Allan variance (Riley and Greenhall, section 4)


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """Inner product without BLAS, whose threads stall on a busy machine."""
    return float(np.einsum("i,i->", a, b))


def _detrend(z: np.ndarray, degree: int, overwrite: bool = False) -> np.ndarray:
    """``z`` minus its least-squares polynomial of ``degree`` (1 or 2) in the sample index.

    On the abscissa scaled to [-1, 1] the basis 1, t, t**2 - mean(t**2) is orthogonal (the grid is
    symmetric), so each coefficient is one projection: a few vectorised passes, no solve. With
    ``overwrite`` the result is written into ``z`` (same numbers, one long array fewer: on long
    records a fresh array costs more in page faults than the arithmetic on it).
    """
    if degree == 1:
        return _without_line(z, overwrite)
    t = np.linspace(-1.0, 1.0, z.size)
    basis = [t] + ([t * t - _dot(t, t) / z.size] if degree == 2 else [])
    norms = [_dot(p, p) for p in basis]
    coefficients = [_dot(p, z) / norm if norm > 0.0 else 0.0 for p, norm in zip(basis, norms)]
    mean = z.mean()
    residual = np.subtract(z, mean, out=z if overwrite else None)
    for p, norm, coefficient in zip(basis, norms, coefficients):
        if norm > 0.0:
            residual -= np.multiply(p, coefficient, out=p)  # each basis vector is used once
    return residual


def _abscissa(size: int):
    """``(start, t)`` of ``np.linspace(-1, 1, size)`` (size >= 2) a block of :data:`_LAG_BLOCK` at a time,
    the same numbers (``i * step - 1``, the last one 1)."""
    step = 2.0 / (size - 1)
    for start in range(0, size, _LAG_BLOCK):
        t = np.arange(start, min(size, start + _LAG_BLOCK), dtype=np.float64)
        t *= step
        t += -1.0
        if start + t.size == size:
            t[-1] = 1.0
        yield start, t


def _without_line(z: np.ndarray, overwrite: bool) -> np.ndarray:
    """:func:`_detrend` of degree 1: ``z`` minus its mean and its projection on the abscissa, which is
    made a block at a time (no second array of an overnight record's length; the sums as one
    projection's to rounding)."""
    norm = projection = 0.0
    for start, t in _abscissa(z.size):
        norm += _dot(t, t)
        projection += _dot(t, z[start : start + t.size])
    coefficient = projection / norm if norm > 0.0 else 0.0
    residual = np.subtract(z, z.mean(), out=z if overwrite else None)
    if norm > 0.0:
        for start, t in _abscissa(z.size):
            residual[start : start + t.size] -= np.multiply(t, coefficient, out=t)
    return residual


def _variance_in_place(z: np.ndarray) -> float:
    """``np.var(z, ddof=1)``, the same operations in the same order, with ``z`` as its work space
    (overwritten): no second array of its length."""
    mean = np.add.reduce(z, keepdims=True) / z.size
    z -= mean
    np.multiply(z, z, out=z)
    return float(np.add.reduce(z)) / (z.size - 1)


#: samples centred at a time by :func:`lag1_autocorrelation` (its work array: 0.5 MB)
_LAG_BLOCK = 1 << 16


def lag1_autocorrelation(z: np.ndarray) -> float:
    """Lag-1 autocorrelation of ``z`` (Riley and Greenhall 2004, Eq. 2); 0 for a constant series.

    The centred series is formed a block at a time (overlapping by one sample), its sums added over
    the blocks: no second array of an overnight record's length (the same sums to rounding)."""
    mean = z.mean()
    denominator = numerator = 0.0
    for start in range(0, z.size, _LAG_BLOCK):
        centred = z[start : start + _LAG_BLOCK + 1] - mean
        inner = centred[:_LAG_BLOCK] if centred.size > _LAG_BLOCK else centred
        denominator += _dot(inner, inner)
        numerator += _dot(centred[:-1], centred[1:])
    if denominator == 0.0:
        return 0.0
    return numerator / denominator


def acf_noise_id(phase: np.ndarray, m: int, data_type: str) -> int:
    """Alpha at averaging factor ``m`` by the lag-1 autocorrelation method.

    Parameters
    ----------
    phase : ndarray
        Cumulative sum of the rate samples (see the module docstring).
    m : int
        Averaging factor.
    data_type : {"rate", "angle"}
        How the data came: rate data are averaged over ``m`` and have their linear drift removed
        (Stable32's frequency route), angle data are decimated by ``m`` and have their quadratic
        trend removed (its phase route).

    Returns
    -------
    int
        Alpha rounded to an integer and clipped to [-2, 2].
    """
    if data_type == "rate":
        z = np.diff(phase[::m])
        z /= m
        z = _detrend(z, 1, overwrite=True)
        offset = 0
    else:
        z = _detrend(phase[::m], 2)
        offset = 2
    d = 0
    while True:
        r1 = lag1_autocorrelation(z)
        delta = r1 / (1.0 + r1)
        if delta < 0.25 or d >= _D_MAX:
            alpha = offset - 2 * d - round(2.0 * delta)
            return int(min(ALPHA_MAX, max(ALPHA_MIN, alpha)))
        z = np.diff(z)
        d += 1


def b1_theory(n: float, mu: int) -> float:
    """Expected B1 ratio (N-sample over 2-sample variance) for ``n`` points and ``AVAR ~ tau**mu``.

    ``mu = -alpha - 1`` for the FM noises (alpha <= 0), -2 for both PM noises.
    """
    n = float(n)
    if mu == 0:
        return n * math.log(n) / (2.0 * (n - 1) * math.log(2.0))
    return n * (1.0 - n**mu) / (2.0 * (n - 1) * (1.0 - 2.0**mu))


def b1_noise_id(phase: np.ndarray, m: int, avar: float) -> int | None:
    """Alpha at ``m`` by the B1 ratio, among white, flicker and random-walk FM (0, -1, -2).

    B1 is the variance of the overlapping ``m``-sample rate averages over the Allan variance, against
    Barnes' expectation for ``N / m`` points, with boundaries at the geometric means of neighbouring
    types. B1 cannot tell the two PM types from white FM with few points, and Stable32 reports only
    alpha <= 0 here; so does this function. ``None`` with fewer than 3 averaged points.

    Parameters
    ----------
    phase : ndarray
        Cumulative sum of the rate samples.
    m : int
        Averaging factor.
    avar : float
        The overlapping Allan variance at ``m``, in the squared units of ``diff(phase)``.
    """
    points = (phase.size - 1) / m
    if points < 3.0 or avar <= 0.0:
        return None
    averages = phase[m:] - phase[:-m]
    averages /= m
    observed = _variance_in_place(averages) / avar
    alpha = 0
    while alpha > ALPHA_MIN:
        boundary = math.sqrt(b1_theory(points, -alpha - 1) * b1_theory(points, -alpha))
        if observed <= boundary:
            break
        alpha -= 1
    return alpha


def identify_noise(phase: np.ndarray, m: int, avar: float, data_type: str) -> int | None:
    """Alpha at ``m``: lag-1 autocorrelation with enough points, else B1; ``None`` if neither applies."""
    if (phase.size - 1) // m >= MIN_POINTS_ACF:
        return acf_noise_id(phase, m, data_type)
    return b1_noise_id(phase, m, avar)
