"""The fair comparison: beside VG1 and VG2, three outputs at the same -3 dB bandwidth, on the same data.

- ``mean_lowpass``: the plain mean of the gyros through the first-order low-pass of that bandwidth,
  started in its steady state (:class:`SteadyLowPass`; started from the first raw sample, its output
  kept the raw sample's spread for a time constant, and on a short record showed VG1 5-10x better
  than the mean where the steady comparison gives about 1.4x);
- ``weighted_mean_lowpass``: the inverse-variance weighted mean (weights R^-1 1 / 1^T R^-1 1, R from
  each gyro's N and the correlation) through the same low-pass;
- ``full_model``: the Kalman VG with the full noise model of the Allan analysis
  (:mod:`~vgyro_gui.core.fusion.full_model`: N, K, the correlation, and each gyro's bias instability as
  a Gauss-Markov state fitted to B), its omega step found for that bandwidth.

:func:`frequency_responses` gives every method's response from a rate common to all gyros, for plots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.fusion.bandwidth import (
    LowPass,
    UnreachableBandwidth,
    inverse_variance_weights,
    omega_std_for_bandwidth,
)
from vgyro_gui.core.fusion.channels import KalmanChannel, MeanChannel, Twin
from vgyro_gui.core.fusion.full_model import GaussMarkovState, full_model
from vgyro_gui.core.fusion.models import omega_var_from_std
from vgyro_gui.core.kalman.filter import LinearGaussianModel
from vgyro_gui.core.kalman.response import common_input_response

#: the comparison outputs, in the order they are shown
COMPARISON_KEYS = ("mean_lowpass", "weighted_mean_lowpass", "full_model")


class SteadyLowPass(LowPass):
    """The first-order :class:`~vgyro_gui.core.fusion.bandwidth.LowPass`, started in its steady state.

    Its state before the first sample is the mean of the first ``m = (2 - alpha) / alpha`` samples
    present in the first block (about two time constants): for white input of variance s^2 that mean
    has the variance s^2 / m = s^2 alpha / (2 - alpha) of the filter's own steady output, so the
    output's spread is the steady one from the first sample on (it looks ahead; the comparison is
    offline). Later blocks are filtered as by ``LowPass``.
    """

    def update(self, x: np.ndarray) -> np.ndarray:
        if self._y is None:
            values = np.asarray(x, dtype=float)
            values = values[np.isfinite(values)]
            if values.size:
                m = max(1, int(round((2.0 - self.alpha) / self.alpha)))
                self._y = float(np.mean(values[:m]))
        return super().update(x)


@dataclass(frozen=True, eq=False)
class Comparison:
    """The comparison methods at one bandwidth.

    Attributes
    ----------
    bandwidth_hz : the -3 dB bandwidth every method is tuned to, Hz.
    weights : (n,) the inverse-variance weights of the weighted mean (sum 1).
    lowpass_alpha : alpha of the first-order low-pass (y += alpha (x - y)).
    gauss_markov : each gyro's Gauss-Markov state of the full model.
    full_model : the full model; ``full_omega_std`` its omega step (deg/s), ``full_bandwidth_hz`` its
        bandwidth as found.
    rate_hz : sample rate, Hz.
    """

    bandwidth_hz: float
    weights: np.ndarray
    lowpass_alpha: float
    gauss_markov: tuple[GaussMarkovState, ...]
    full_model: LinearGaussianModel
    full_omega_std: float
    full_bandwidth_hz: float
    rate_hz: float

    def channels(self, twin: np.ndarray | None = None) -> dict[str, KalmanChannel | MeanChannel]:
        """Fresh channels of the three outputs (:data:`COMPARISON_KEYS`), to stream a record through;
        each with a :class:`~vgyro_gui.core.fusion.channels.Twin` of the record ``twin`` if given."""
        n = self.weights.size

        def twin_of() -> Twin | None:
            return None if twin is None else Twin(twin)

        return {
            "mean_lowpass": MeanChannel(
                np.full(n, 1.0 / n), SteadyLowPass(self.bandwidth_hz, self.rate_hz), twin_of()
            ),
            "weighted_mean_lowpass": MeanChannel(
                self.weights, SteadyLowPass(self.bandwidth_hz, self.rate_hz), twin_of()
            ),
            "full_model": KalmanChannel(self.full_model, twin_of()),
        }

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form of how the methods were built."""
        return {
            "bandwidth_hz": self.bandwidth_hz,
            "weights": self.weights.tolist(),
            "lowpass_alpha": self.lowpass_alpha,
            "full_model": {
                "omega_std": self.full_omega_std,
                "bandwidth_hz": self.full_bandwidth_hz,
                "gauss_markov": [s.to_dict() for s in self.gauss_markov],
            },
        }


def build_comparison(
    bandwidth_hz: float,
    rate_hz: float,
    rrw_cov: np.ndarray,
    arw_cov: np.ndarray,
    white_cov: np.ndarray,
    correlation: np.ndarray,
    gauss_markov: Sequence[GaussMarkovState],
) -> Comparison:
    """The three comparison methods at ``bandwidth_hz``.

    Parameters
    ----------
    bandwidth_hz, rate_hz : float
        The bandwidth to tune to and the sample rate, Hz.
    rrw_cov, arw_cov : ndarray (n, n)
        Q' and R as in the conventional model (R with quantization where the VGs have it).
    white_cov : ndarray (n, n)
        R from N and the correlation alone: the weights' covariance.
    correlation : ndarray (n, n)
        rho between the gyros.
    gauss_markov : sequence of GaussMarkovState
        Each gyro's bias-instability state.
    """
    period = 1.0 / rate_hz
    states = tuple(gauss_markov)

    def build(omega_std: float) -> LinearGaussianModel:
        return full_model(
            rrw_cov, arw_cov, omega_var_from_std(omega_std, period), period, states, correlation
        )

    try:
        omega_std, found = omega_std_for_bandwidth(build, bandwidth_hz, rate_hz)
    except UnreachableBandwidth as exc:  # said as the comparison's, not VG1's or VG2's
        raise UnreachableBandwidth(
            f"the comparison's full-noise-model VG (each gyro's bias instability a Gauss-Markov state): {exc}"
        ) from None
    return Comparison(
        bandwidth_hz=float(bandwidth_hz),
        weights=inverse_variance_weights(white_cov),
        lowpass_alpha=LowPass(bandwidth_hz, rate_hz).alpha,
        gauss_markov=states,
        full_model=build(omega_std),
        full_omega_std=omega_std,
        full_bandwidth_hz=found,
        rate_hz=float(rate_hz),
    )


def frequency_responses(result, freqs_hz: np.ndarray) -> dict[str, np.ndarray]:
    """|response| of each output of a ``FusionResult`` from a rate common to all gyros, at ``freqs_hz``:
    VG1, VG2, and the comparison methods when computed (the low-passed means' DC gain is 1)."""
    rate = result.rate_hz
    out = {
        "vg1": np.abs(common_input_response(result.vg1_model, freqs_hz, rate)),
        "vg2": np.abs(common_input_response(result.vg2_model, freqs_hz, rate)),
    }
    c = result.comparison
    if c is not None:
        lowpass = np.abs(LowPass(c.bandwidth_hz, rate).response(freqs_hz, rate))
        out["mean_lowpass"] = out["weighted_mean_lowpass"] = lowpass
        out["full_model"] = np.abs(common_input_response(c.full_model, freqs_hz, rate))
    return out
