"""The converged Kalman filter as a linear time-invariant system: its gain, its frequency response from a
signal common to every measurement to one state, and its -3 dB bandwidth.

Once the gain has converged to K, the filter is x_k = A x_{k-1} + K z_k with A = (I - K H) F. A rate u
common to all gyros enters as z_k = u_k 1 (1 = ones(m)), so the transfer function from u to state s is

    H_s(e^{jw}) = e_s^T (I - A e^{-jw})^{-1} K 1,     w = 2 pi f T.

The paper's models have a mode of A at 1 that the data cannot see (the sum of the biases against omega);
a common input does not excite it (``K 1`` has no component along it), and the gain at DC is taken as
the limit at w -> 0, evaluated at w = :data:`DC_FRACTION` of the Nyquist frequency.

The bandwidth is the lowest frequency where ``|H_s(f)| / |H_s(0)|`` falls to 1/sqrt(2) (-3 dB relative
to the gain at DC), found by a bracketing root find on a log grid of frequencies.
"""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.kalman.fast import FilterEngine
from vgyro_gui.core.kalman.filter import LinearGaussianModel

#: the frequency, as a fraction of Nyquist, at which the gain "at DC" is evaluated
DC_FRACTION = 1e-9
#: the smallest |gain at DC| (state units per unit of the common rate) that is a gain and not rounding:
#: sqrt(machine epsilon). The response is a solve with (I - A e^{-jw}), nearly singular at DC where A has
#: its mode at 1, so about half the digits go; a filter that hands the state less of a constant rate than
#: that passes nothing of it (e.g. a VG whose omega step is ~1e-12 deg/s: its "bandwidth" is noise)
MIN_DC_GAIN = float(np.sqrt(np.finfo(float).eps))
#: points of the log grid that brackets the -3 dB frequency
GRID_POINTS = 400
HALF_POWER = 1.0 / np.sqrt(2.0)


class ZeroDCGain(ValueError):
    """A response with no gain at DC: the filter passes nothing of a constant rate (no bandwidth)."""


def converged_gain(model: LinearGaussianModel, engine: FilterEngine | None = None) -> np.ndarray:
    """The Kalman gain (n, m) the filter of ``model`` converges to from its ``P0``
    (:meth:`~vgyro_gui.core.kalman.fast.FilterEngine.converged_gain`).

    Raises
    ------
    ValueError
        When the gain does not converge.
    """
    return (engine or FilterEngine(model)).converged_gain(model.P0)


def common_input_response(
    model: LinearGaussianModel, freqs_hz: np.ndarray, rate_hz: float, state: int = -1, gain=None
) -> np.ndarray:
    """Complex frequency response (len(freqs),) of the converged filter from a rate common to all
    measurements to state ``state`` (default: the last one, omega), at ``freqs_hz`` (Hz, >= 0)."""
    K = converged_gain(model) if gain is None else gain
    A = (np.eye(model.n_states) - K @ model.H) @ model.F
    b = K @ np.ones(model.n_obs)
    f = np.maximum(np.asarray(freqs_hz, dtype=float), DC_FRACTION * rate_hz / 2)
    z_inv = np.exp(-2j * np.pi * f / rate_hz)
    systems = np.eye(model.n_states)[None] - A[None] * z_inv[:, None, None]
    x = np.linalg.solve(systems, np.broadcast_to(b.astype(complex), (f.size, b.size))[..., None])[..., 0]
    return x[:, state]


def bandwidth_hz(response, rate_hz: float) -> float:
    """The -3 dB bandwidth (Hz) of a frequency response relative to its gain at DC.

    Parameters
    ----------
    response : callable
        ``response(freqs_hz) -> complex array``, the frequency response.
    rate_hz : float
        Sample rate; the bandwidth lies below Nyquist.

    Returns
    -------
    float
        The lowest frequency of the log grid's first crossing of 1/sqrt(2) of the DC gain, refined by
        Brent's method; ``rate_hz / 2`` (Nyquist) when the gain never falls that far.

    Raises
    ------
    ZeroDCGain
        When the gain at DC is below :data:`MIN_DC_GAIN` (rounding, not a gain).
    """
    from scipy.optimize import brentq

    nyquist = rate_hz / 2
    dc = abs(response(np.array([0.0]))[0])
    if dc < MIN_DC_GAIN:
        raise ZeroDCGain(f"the gain at DC is {dc:.3g}, below {MIN_DC_GAIN:.2g}: no bandwidth relative to it")
    grid = np.geomspace(nyquist * 1e-12, nyquist, GRID_POINTS)
    ratio = np.abs(response(grid)) / dc - HALF_POWER
    below = np.flatnonzero(ratio < 0)
    if below.size == 0:
        return float(nyquist)
    i = int(below[0])
    if i == 0:
        return float(grid[0])

    def excess(log_f: float) -> float:
        return float(abs(response(np.array([np.exp(log_f)]))[0]) / dc - HALF_POWER)

    return float(np.exp(brentq(excess, np.log(grid[i - 1]), np.log(grid[i]), xtol=1e-12)))


def filter_bandwidth_hz(model: LinearGaussianModel, rate_hz: float, state: int = -1) -> float:
    """-3 dB bandwidth (Hz) of the converged filter of ``model``, common input to ``state``."""
    K = converged_gain(model)
    return bandwidth_hz(lambda f: common_input_response(model, f, rate_hz, state, K), rate_hz)
