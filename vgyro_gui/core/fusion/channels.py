"""Fusion outputs computed block by block: each channel turns blocks of gyro rates (k, n) into blocks of
one output (k,), keeping its state between blocks, so a record of any length streams through in bounded
memory and gives the same numbers however it is split.

- :class:`KalmanChannel`: a virtual gyroscope, the omega state (last state) of a Kalman model; NaN in
  the rows where no gyro was measured (the filter predicts over them; the prediction is not shown).
- :class:`MeanChannel`: a weighted mean of the gyros (the plain mean: equal weights), optionally through
  a first-order :class:`~vgyro_gui.core.fusion.bandwidth.LowPass`; NaN in the rows where any gyro is
  missing (the mean of all gyros does not exist there), which the low-pass holds its state over.
"""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.fusion.bandwidth import LowPass
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel, StreamingFilter


class KalmanChannel:
    """The omega state of ``model`` filtered over the stream."""

    def __init__(self, model: LinearGaussianModel) -> None:
        self.model = model
        self._filter = StreamingFilter(model)

    def update(self, block: np.ndarray) -> np.ndarray:
        """The next block's output (k,), deg/s."""
        omega = self._filter.update(block)[:, -1]
        missing = np.isnan(block).all(axis=1)
        if missing.any():
            omega[missing] = np.nan
        return omega


class MeanChannel:
    """``block @ weights``, low-passed by ``lowpass`` when given."""

    def __init__(self, weights: np.ndarray, lowpass: LowPass | None = None) -> None:
        self.weights = np.asarray(weights, dtype=float)
        self.lowpass = lowpass

    def update(self, block: np.ndarray) -> np.ndarray:
        """The next block's output (k,), deg/s."""
        if self.weights.size and np.allclose(self.weights, self.weights[0]):
            mean = block.mean(axis=1)  # the plain mean exactly as before (same rounding)
        else:
            mean = block @ self.weights
        return mean if self.lowpass is None else self.lowpass.update(mean)


def run_channel(channel: KalmanChannel | MeanChannel, data: np.ndarray) -> np.ndarray:
    """A channel's output (N,) over a whole record (N, n), fed in blocks of
    :data:`~vgyro_gui.core.kalman.filter.SEGMENT` (which bounds the batch engine's memory)."""
    out = np.empty(data.shape[0])
    for start in range(0, data.shape[0], SEGMENT):
        out[start : start + SEGMENT] = channel.update(data[start : start + SEGMENT])
    return out
