"""Streaming generators of the IEEE Std 952 noise terms, one array of gyros at a time.

Each source produces the rate error of ``n`` gyros in deg/s, block by block, carrying its state
between blocks: drawing ``a`` samples then ``b`` samples gives exactly (bit for bit) the numbers
of one draw of ``a + b`` samples. The random numbers are drawn sample-major from the source's own
:class:`numpy.random.Generator`, and every recursion is written so that splitting it into blocks
does not change its floating-point arithmetic.

Coefficients here are in SI-like units (deg, deg/s^0.5, deg/s, deg/s^1.5, deg/s^2); the public
:class:`vgyro_gui.core.simulation.gyro_array.GyroNoise` holds them in the IEEE customary units and converts.

The flicker (bias instability) term is a bank of first-order Gauss-Markov (discrete AR(1))
processes; see :func:`flicker_bank` for its construction and calibrated band.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol, cast

import numpy as np

#: Allan deviation of flicker rate noise of coefficient B, over B: sqrt(2 ln 2 / pi) ~ 0.664.
FLICKER_ADEV_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)

#: The AR(1) bank: time constants T * 10^(k / _PER_DECADE) for k = 0 .. _DECADES * _PER_DECADE.
_PER_DECADE = 2
_DECADES = 9
#: the averaging factors m (tau = m T) over which the bank's weights are fitted to a flat ADEV
FLICKER_FLAT_M = (2, 10**8)


class NoiseSource(Protocol):
    """A stateful generator of one noise term for ``n`` gyros."""

    def next_block(self, count: int) -> np.ndarray:
        """The next ``count`` samples, shape ``(count, n)``, deg/s."""
        ...


def ar1_allan_variance(x: float, m: np.ndarray) -> np.ndarray:
    """Allan variance of a unit-variance discrete AR(1) process, in units of its variance.

    The process is ``y[k] = a y[k-1] + sqrt(1 - a^2) e[k]`` with ``a = exp(-x)``, ``x = T / Tc``
    (sample period over time constant), i.e. a first-order Gauss-Markov process sampled every T.

    Parameters
    ----------
    x : float
        Sample period over the time constant, > 0.
    m : ndarray
        Averaging factors (tau = m T), >= 1.

    Returns
    -------
    ndarray
        The exact Allan variance of sample means over m samples. Where ``m x < 1e-3`` (tau far
        below the time constant) the process is indistinguishable from a random walk of step
        variance ``1 - a^2`` and that form is used, avoiding cancellation (relative error ~ m x).
    """
    m = np.asarray(m, dtype=float)
    a = math.exp(-x)
    b = -math.expm1(-x)  # 1 - a, accurately
    u = -np.expm1(-m * x)  # 1 - a^m
    # Var(S_2m - 2 S_m) from Var(S_m) = m + 2 a (m b - u) / b^2, simplified
    exact = 1.0 / m + a * (2.0 * m * b - u * (2.0 + u)) / (m * b) ** 2
    random_walk = (1.0 - a * a) * (2.0 * m * m + 1.0) / (6.0 * m)
    return np.where(m * x < 1e-3, random_walk, exact)


@dataclass(frozen=True)
class FlickerBank:
    """The AR(1) bank that makes flicker rate noise.

    Attributes
    ----------
    x : ndarray
        Sample period over time constant of each process, ``10^(-k/2)``, k = 0 .. 18: time
        constants from T to 10^9 T.
    weights : ndarray
        Variance of each process for an Allan deviation of 1 over the flat band.
    """

    x: np.ndarray
    weights: np.ndarray

    def allan_variance(self, m: np.ndarray) -> np.ndarray:
        """Exact Allan variance of the bank's sum at averaging factors ``m`` (flat level 1)."""
        terms = (w * ar1_allan_variance(float(xk), m) for xk, w in zip(self.x, self.weights))
        return cast(np.ndarray, sum(terms))  # the bank has at least one process


@functools.cache
def flicker_bank() -> FlickerBank:
    """The flicker bank, its weights fitted once (non-negative least squares).

    The time constants are T * 10^(k/2), k = 0 .. 18 (T the sample period, two per decade, nine
    decades). Each process starts from its stationary distribution, so the sum is stationary
    from the first sample (the slow processes then act as a random turn-on bias, as in a real
    gyro). The weights are fitted so that the exact Allan variance of the sum is 1 over
    ``FLICKER_FLAT_M`` = 2 .. 10^8 sample periods; there it is flat within 0.05 % (at 100 Hz:
    from 0.02 s to 10^6 s, about 11.6 days, well beyond any recording). At tau = T it is 2.4 %
    high; beyond 10^8 T it departs (+1 % at 3e8 T, up to +10 % near 2e9 T), then falls off as
    the bank runs out of memory. The weights depend only on tau / T, so the same bank serves
    every sample rate.
    """
    x = 10.0 ** (-np.arange(_DECADES * _PER_DECADE + 1) / _PER_DECADE)
    lo, hi = FLICKER_FLAT_M
    m = np.unique(np.round(np.logspace(np.log10(lo), np.log10(hi), 400)))
    columns = np.array([ar1_allan_variance(float(xk), m) for xk in x]).T
    from scipy.optimize import nnls  # imported here: a hardware session never simulates

    weights, _ = nnls(columns, np.ones(m.size))
    return FlickerBank(x=x, weights=weights)


def _gyro_scale(values: np.ndarray) -> np.ndarray:
    return np.asarray(values, dtype=float).reshape(1, -1)


class WhiteAngleNoise:
    """Quantization noise: white angle noise of std Q (deg) per sample, differenced into rate.

    Its Allan variance is exactly ``3 Q^2 / tau^2``.
    """

    def __init__(self, q_deg: np.ndarray, rate_hz: float, rng: np.random.Generator) -> None:
        self._scale = _gyro_scale(q_deg)
        self._rate_hz = rate_hz
        self._rng = rng
        self._last = rng.standard_normal(self._scale.shape) * self._scale

    def next_block(self, count: int) -> np.ndarray:
        angle = self._rng.standard_normal((count, self._scale.shape[1])) * self._scale
        joined = np.concatenate([self._last, angle])
        self._last = joined[-1:].copy()
        return np.diff(joined, axis=0) * self._rate_hz


class WhiteRateNoise:
    """Angle random walk: white rate noise, optionally correlated between gyros.

    Per-sample std ``N sqrt(rate_hz)`` for N in deg/s^0.5, so the Allan variance is ``N^2/tau``.

    Parameters
    ----------
    n_deg_rt_s : ndarray
        N of each gyro, deg/s^0.5.
    rate_hz : float
        Sample rate, Hz.
    rng : numpy.random.Generator
        This source's generator.
    cholesky : ndarray or None
        Lower Cholesky factor of the gyros' correlation matrix, or None for independent gyros.
    """

    def __init__(
        self,
        n_deg_rt_s: np.ndarray,
        rate_hz: float,
        rng: np.random.Generator,
        cholesky: np.ndarray | None = None,
    ) -> None:
        self._scale = _gyro_scale(n_deg_rt_s) * math.sqrt(rate_hz)
        self._rng = rng
        self._cholesky = cholesky

    def next_block(self, count: int) -> np.ndarray:
        z = self._rng.standard_normal((count, self._scale.shape[1]))
        if self._cholesky is not None:
            # column by column rather than a matrix product, whose BLAS rounding may depend on
            # the block length
            mixed = np.zeros_like(z)
            for j in range(z.shape[1]):
                mixed += z[:, j : j + 1] * self._cholesky[:, j]
            z = mixed
        return z * self._scale


class FlickerRateNoise:
    """Bias instability: flicker rate noise whose Allan deviation is flat at 0.664 B.

    A weighted sum of the AR(1) processes of :func:`flicker_bank`, each carrying its state
    between blocks.

    Parameters
    ----------
    b_deg_s : ndarray
        B of each gyro, deg/s.
    rng : numpy.random.Generator
        This source's generator.
    """

    def __init__(self, b_deg_s: np.ndarray, rng: np.random.Generator) -> None:
        bank = flicker_bank()
        self._scale = _gyro_scale(b_deg_s) * FLICKER_ADEV_FACTOR
        self._rng = rng
        self._a = np.exp(-bank.x)
        self._gain = np.sqrt(-np.expm1(-2.0 * bank.x))  # sqrt(1 - a^2): unit variance
        self._amplitude = np.sqrt(bank.weights)
        n = self._scale.shape[1]
        # lfilter state of y[k] = a y[k-1] + g e[k] is a * y[k-1]; start from stationarity
        start = rng.standard_normal((bank.x.size, n))
        self._state = (self._a[:, None] * start)[:, None, :]  # (processes, 1, n)

    def next_block(self, count: int) -> np.ndarray:
        from scipy.signal import lfilter  # imported here: a hardware session never simulates

        n = self._scale.shape[1]
        z = self._rng.standard_normal((count, self._a.size, n))
        total = np.zeros((count, n))
        for k, a in enumerate(self._a):
            y, self._state[k] = lfilter([self._gain[k]], [1.0, -a], z[:, k, :], axis=0, zi=self._state[k])
            total += self._amplitude[k] * y
        return total * self._scale


class RateRandomWalk:
    """Rate random walk: the rate integrates white noise; Allan variance ``K^2 tau / 3``.

    Steps of std ``K sqrt(T)`` per sample (K in deg/s^1.5), starting from zero; for tau = m T
    the exact discrete Allan variance is ``K^2 tau/3 (1 + 1/(2 m^2))``.
    """

    def __init__(self, k_deg_s15: np.ndarray, rate_hz: float, rng: np.random.Generator) -> None:
        self._scale = _gyro_scale(k_deg_s15) / math.sqrt(rate_hz)
        self._rng = rng
        self._last = np.zeros(self._scale.shape)

    def next_block(self, count: int) -> np.ndarray:
        steps = self._rng.standard_normal((count, self._scale.shape[1])) * self._scale
        steps[:1] += self._last  # the carried value joins the sum as one running total would
        walk = np.cumsum(steps, axis=0)
        if count:
            self._last = walk[-1:].copy()
        return walk


class RateRamp:
    """Rate ramp: a constant slope R (deg/s^2), rate ``R t``; Allan variance ``R^2 tau^2 / 2``."""

    def __init__(self, r_deg_s2: np.ndarray, rate_hz: float) -> None:
        self._scale = _gyro_scale(r_deg_s2)
        self._rate_hz = rate_hz
        self._done = 0

    def next_block(self, count: int) -> np.ndarray:
        t = (self._done + np.arange(count)) / self._rate_hz
        self._done += count
        return t[:, None] * self._scale
