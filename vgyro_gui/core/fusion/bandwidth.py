"""Bandwidth of the virtual gyroscopes and of the low-passed means they are compared with.

- :func:`omega_std_for_bandwidth`: the omega step sigma' (deg/s per sample) at which a virtual gyroscope
  has a requested -3 dB bandwidth, by a root find on its converged filter
  (:mod:`vgyro_gui.core.kalman.response`); each VG gets its own sigma'.
- :class:`LowPass`: the first-order low-pass y_k = y_{k-1} + alpha (x_k - y_{k-1}) with its -3 dB
  point exactly at the requested bandwidth, for the plain and the weighted mean. First order because a
  virtual gyroscope's omega is a random walk seen through white noise, whose steady-state Kalman filter
  is this very smoother: the comparison at equal bandwidth is then like for like.
- :func:`inverse_variance_weights`: the weights of the best linear unbiased mean of gyros with white
  noise covariance R (from N and the correlation).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from vgyro_gui.core.kalman.filter import LinearGaussianModel
from vgyro_gui.core.kalman.response import ZeroDCGain, filter_bandwidth_hz
from vgyro_gui.errors import DataError

#: the omega steps (deg/s per sample) the root find brackets the bandwidth in
OMEGA_STD_RANGE = (1e-12, 1e3)
#: relative tolerance of the root find on the bandwidth
BANDWIDTH_RTOL = 1e-6
#: ln(bandwidth / asked) of a filter with no gain at DC: as far below any bandwidth as a float allows
NO_BANDWIDTH = -700.0


def check_bandwidth(hz: float, rate_hz: float) -> float:
    """``hz`` as a float if it lies strictly between 0 and Nyquist, else a :class:`DataError`."""
    hz = float(hz)
    if not (np.isfinite(hz) and 0.0 < hz < rate_hz / 2):
        raise DataError(f"the bandwidth must be > 0 and below Nyquist ({rate_hz / 2:g} Hz), got {hz:g} Hz")
    return hz


def omega_std_for_bandwidth(
    build: Callable[[float], LinearGaussianModel], hz: float, rate_hz: float
) -> tuple[float, float]:
    """The omega step at which ``build(omega_std)``'s converged filter has a -3 dB bandwidth of ``hz``.

    Parameters
    ----------
    build : callable
        ``build(omega_std) -> LinearGaussianModel``, the VG's model for an omega step in deg/s.
    hz : float
        The requested bandwidth, Hz (0 < hz < Nyquist).
    rate_hz : float
        Sample rate, Hz.

    Returns
    -------
    (omega_std, bandwidth) : tuple of float
        The omega step in deg/s and the bandwidth it gives, Hz (equal to ``hz`` to
        :data:`BANDWIDTH_RTOL`).

    Raises
    ------
    UnreachableBandwidth
        When no omega step in :data:`OMEGA_STD_RANGE` reaches ``hz`` (a ``DataError``).
    ValueError
        When the filter has a steady gain at none of the steps tried (the first step's error).
    """
    from scipy.optimize import brentq

    hz = check_bandwidth(hz, rate_hz)

    unsettled: list[ValueError] = []

    def log_excess(log_std: float) -> float:
        try:
            return math.log(filter_bandwidth_hz(build(math.exp(log_std)), rate_hz) / hz)
        except ZeroDCGain:  # at this omega step the filter passes nothing of the rate: no bandwidth
            return NO_BANDWIDTH
        except ValueError as exc:  # no steady gain at this step (e.g. a gyro whose K is 0): none either
            unsettled.append(exc)
            return NO_BANDWIDTH

    # From the largest step down: the bandwidth grows with the omega step, and where the step is so small
    # that omega's gain nears rounding its computed bandwidth is the least sure, so the crossing nearest
    # the top is the one taken. A step with no bandwidth at all brackets nothing: the edge between a
    # bandwidth and none is where omega's gain falls below rounding, not where the bandwidth is ``hz``
    grid = np.linspace(math.log(OMEGA_STD_RANGE[1]), math.log(OMEGA_STD_RANGE[0]), 16)
    values = [log_excess(grid[0])]
    for i in range(1, grid.size):
        values.append(log_excess(grid[i]))
        if abs(values[-1]) <= BANDWIDTH_RTOL:  # a step of the grid has it (e.g. the step VG1 was given)
            std = math.exp(grid[i])
            return std, filter_bandwidth_hz(build(std), rate_hz)
        if NO_BANDWIDTH < values[-1] <= 0.0 <= values[-2]:
            log_std = brentq(log_excess, grid[i], grid[i - 1], rtol=BANDWIDTH_RTOL, xtol=1e-9)
            std = math.exp(log_std)
            return std, filter_bandwidth_hz(build(std), rate_hz)
    reached = [math.exp(v) * hz for v in values if v > NO_BANDWIDTH]
    if not reached and unsettled:
        raise unsettled[0]  # the filter settles at no step: why, rather than "no bandwidth"
    span = f"from {min(reached):.3g} to {max(reached):.3g} Hz" if reached else "none at all"
    why = f"; at {len(unsettled)} of the {grid.size} steps tried {unsettled[0]}" if unsettled else ""
    raise UnreachableBandwidth(
        f"no omega step gives a bandwidth of {hz:g} Hz ({span} over omega steps {OMEGA_STD_RANGE[0]:g} to "
        f"{OMEGA_STD_RANGE[1]:g} deg/s){why}"
    )


def lowpass_alpha(hz: float, rate_hz: float) -> float:
    """alpha of the first-order low-pass whose gain is 1/sqrt(2) of its DC gain (1) at ``hz``.

    |H|^2 = alpha^2 / (1 - 2 beta cos w + beta^2) with beta = 1 - alpha and w = 2 pi hz / rate; setting it
    to 1/2 gives beta^2 - (4 - 2 cos w) beta + 1 = 0, whose root below 1 is taken. With
    d = 1 - cos w = 2 sin^2(w / 2) that is alpha = sqrt(2 d + d^2) - d (no cancellation at small w).
    """
    d = 2 * math.sin(math.pi * check_bandwidth(hz, rate_hz) / rate_hz) ** 2
    return math.sqrt(2 * d + d * d) - d


class UnreachableBandwidth(DataError):
    """No omega step gives the bandwidth asked for (the gyros' noise terms set the filter's range)."""


class LowPass:
    """The first-order low-pass of :func:`lowpass_alpha` for a stream, one channel.

    It starts at the first sample (no transient from zero). NaN samples (gaps) hold the state and give
    NaN out.

    Parameters
    ----------
    hz, rate_hz : float
        Bandwidth and sample rate, Hz.
    """

    def __init__(self, hz: float, rate_hz: float) -> None:
        self.hz = float(hz)
        self.alpha = lowpass_alpha(hz, rate_hz)
        self._y: float | None = None

    def response(self, freqs_hz: np.ndarray, rate_hz: float) -> np.ndarray:
        """The complex frequency response at ``freqs_hz``."""
        z_inv = np.exp(-2j * np.pi * np.asarray(freqs_hz, dtype=float) / rate_hz)
        return self.alpha / (1 - (1 - self.alpha) * z_inv)

    def update(self, x: np.ndarray) -> np.ndarray:
        """Filter the next block of samples (1-D) and return it filtered."""
        from scipy.signal import lfilter

        x = np.asarray(x, dtype=float)
        out = np.full(x.shape, np.nan)
        present = np.isfinite(x)
        values = x[present]
        if values.size == 0:
            return out
        if self._y is None:
            self._y = float(values[0])
        a = self.alpha
        y = lfilter([a], [1.0, a - 1.0], values, zi=[(1.0 - a) * self._y])[0]
        self._y = float(y[-1])
        out[present] = y
        return out


def inverse_variance_weights(arw_cov: np.ndarray) -> np.ndarray:
    """Weights w = R^-1 1 / (1^T R^-1 1) (sum 1) of the minimum-variance unbiased mean of the gyros,
    for white-noise covariance ``arw_cov`` (n, n, e.g. :func:`~vgyro_gui.core.fusion.models.arw_covariance`
    from N and the correlation)."""
    ones = np.ones(arw_cov.shape[0])
    w = np.linalg.solve(arw_cov, ones)
    return w / w.sum()
