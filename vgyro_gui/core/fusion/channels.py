"""Fusion outputs computed block by block: each channel turns blocks of gyro rates (k, n) into blocks of
one output (k,), keeping its state between blocks, so a record of any length streams through in bounded
memory and gives the same numbers however it is split.

- :class:`KalmanChannel`: a virtual gyroscope, the omega state (last state) of a Kalman model; NaN in
  the rows where no gyro was measured (the filter predicts over them; the prediction is not shown).
- :class:`MeanChannel`: a weighted mean of the gyros (the plain mean: equal weights), optionally through
  a first-order :class:`~vgyro_gui.core.fusion.bandwidth.LowPass`; NaN in the rows where any gyro is
  missing (the mean of all gyros does not exist there), which the low-pass holds its state over.

Either may run a *twin* record beside the stream (:class:`Twin`: the dynamic check's turntable run, the
gyros' first samples plus a known rate): row for row from the stream's start, its output the one a
fresh channel would give over it. A Kalman channel filters both with one set of gains
(:class:`~vgyro_gui.core.kalman.filter.StreamingFilter`), so the twin costs the state recursion only.
"""

from __future__ import annotations

import copy

import numpy as np

from vgyro_gui.core.fusion.bandwidth import LowPass
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel, StreamingFilter


class Twin:
    """A record (T, n) run beside a channel's stream from its first row (T may be shorter than the
    stream); ``output`` (T,) fills as the stream's blocks pass, deg/s."""

    def __init__(self, record: np.ndarray) -> None:
        self.record = record
        self.output = np.full(record.shape[0], np.nan)
        self._row = 0

    def rows(self, block: np.ndarray) -> np.ndarray | None:
        """The twin's rows beside the stream's next ``block`` (k, n), the block's own rows past the
        twin's end (their output is not kept); None once the twin has ended."""
        start, self._row = self._row, self._row + block.shape[0]
        if start >= self.record.shape[0]:
            return None
        part = self.record[start : self._row]
        return part if part.shape[0] == block.shape[0] else np.concatenate([part, block[part.shape[0] :]])

    def keep(self, out: np.ndarray) -> None:
        """Keep the twin's output (k,) of the block :meth:`rows` last paired."""
        start = self._row - out.shape[0]
        kept = min(out.shape[0], self.output.shape[0] - start)
        self.output[start : start + kept] = out[:kept]


class KalmanChannel:
    """The omega state of ``model`` filtered over the stream (and over ``twin``'s record beside it)."""

    def __init__(self, model: LinearGaussianModel, twin: Twin | None = None) -> None:
        self.model = model
        self.twin = twin
        self._filter = StreamingFilter(model)

    def update(self, block: np.ndarray) -> np.ndarray:
        """The next block's output (k,), deg/s."""
        paired = self.twin.rows(block) if self.twin is not None else None
        result = self._filter.update_full(block, paired)
        missing = np.isnan(block).all(axis=1)
        omega = _shown(result.x[:, -1], missing)
        if paired is not None and self.twin is not None and result.twin_x is not None:
            self.twin.keep(_shown(result.twin_x[:, -1], missing))
        return omega


class MeanChannel:
    """``block @ weights``, low-passed by ``lowpass`` when given (a fresh copy of it for ``twin``)."""

    def __init__(self, weights: np.ndarray, lowpass: LowPass | None = None, twin: Twin | None = None) -> None:
        self.weights = np.asarray(weights, dtype=float)
        self.lowpass = lowpass
        self.twin = twin
        self._twin_lowpass = copy.deepcopy(lowpass)

    def update(self, block: np.ndarray) -> np.ndarray:
        """The next block's output (k,), deg/s."""
        if self.twin is not None:
            paired = self.twin.rows(block)
            if paired is not None:
                self.twin.keep(self._output(paired, self._twin_lowpass))
        return self._output(block, self.lowpass)

    def _output(self, block: np.ndarray, lowpass: LowPass | None) -> np.ndarray:
        if self.weights.size and np.allclose(self.weights, self.weights[0]):
            mean = block.mean(axis=1)  # the plain mean exactly as before (same rounding)
        else:
            mean = block @ self.weights
        return mean if lowpass is None else lowpass.update(mean)


def _shown(omega: np.ndarray, missing: np.ndarray) -> np.ndarray:
    """``omega`` (k,), NaN in the ``missing`` rows (no gyro measured: the prediction is not shown)."""
    omega = np.array(omega)
    if missing.any():
        omega[missing] = np.nan
    return omega


def run_channel(channel: KalmanChannel | MeanChannel, data: np.ndarray) -> np.ndarray:
    """A channel's output (N,) over a whole record (N, n), fed in blocks of
    :data:`~vgyro_gui.core.kalman.filter.SEGMENT` (which bounds the batch engine's memory)."""
    out = np.empty(data.shape[0])
    for start in range(0, data.shape[0], SEGMENT):
        out[start : start + SEGMENT] = channel.update(data[start : start + SEGMENT])
    return out
