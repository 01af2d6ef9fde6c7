"""What the Fusion tab draws while its filters run: each output so far, at a cost that does not grow
with the record.

The filters hand over their outputs after every block (``core.fusion.options.PartialFusion``: about
45 blocks per filter on an 8 h record). Drawing the whole output so far each time cost the GUI thread
O(N) per block, so O(N^2 / block) over a run (25 s of an 8 h fusion, holding the GIL that the
filters' worker needs). :class:`OutputPreview` instead looks only at the samples that arrived since
the last block:

- the curve is peak-decimated into bins fixed by the whole record's length (:data:`PREVIEW_BINS`):
  each bin's minimum and maximum, the way pyqtgraph's "peak" downsampling draws it, so spikes stay
  visible; records of up to 2 x PREVIEW_BINS samples are drawn as they are;
- the running 1-sigma is read at the same points as :func:`running_std` on the finished output
  (geometric in the samples since the warm-up, fixed by the record's length), from running sums
  carried over from block to block.

The finished run's curves are drawn from the full outputs (:meth:`FusionPlots.show_result`), so the
preview never stands in for a result; its running 1-sigma reads the preview's sums on to the end of
the output (the same sums :func:`running_std` would build from the start, without reading the first
samples again).
"""

from __future__ import annotations

import numpy as np

#: bins of the preview curve of a long record (two points each: the bin's minimum and maximum)
PREVIEW_BINS = 2000
#: points of the running 1-sigma curves
RUNNING_POINTS = 600
#: samples after the warm-up whose mean centres the running sums (it keeps their rounding small)
CENTRE_SAMPLES = 1000


def running_picks(samples: int, start: int, points: int = RUNNING_POINTS) -> np.ndarray:
    """The sample counts k - start (>= 2, increasing) at which the running 1-sigma is read: about
    ``points`` of them spaced geometrically up to ``samples - start``."""
    if samples - start < 3:
        return np.empty(0, dtype=int)
    return np.unique(np.geomspace(2, samples - start, points).astype(int))


def running_std(x: np.ndarray, start: int, points: int = RUNNING_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """The 1-sigma of the finite values of ``x[start:k]`` at ~``points`` values of k: (k, std) in
    the units of ``x``. Missing samples (NaN, e.g. a gap) are left out of the count."""
    sums = RunningSums(len(x), start, points)
    sums.extend(np.asarray(x, dtype=float))
    return sums.curve()


class RunningSums:
    """The running 1-sigma of a series that arrives in pieces, read at :func:`running_picks`.

    Parameters
    ----------
    samples : int
        The whole series' length (it fixes the picks).
    start : int
        The first sample counted (the end of the warm-up).
    points : int
        About how many picks.
    """

    def __init__(self, samples: int, start: int, points: int = RUNNING_POINTS) -> None:
        self.samples = samples
        self.start = start
        self._picks = start + running_picks(samples, start, points)  # exclusive ends k
        self._centred_on = min(samples, start + CENTRE_SAMPLES)  # the samples the centre needs
        self._seen = 0  # samples of the series read so far
        self._centre: float | None = None
        self._totals = np.zeros(3)  # count, sum and sum of squares of the centred values read
        self._k: list[np.ndarray] = []
        self._std: list[np.ndarray] = []

    def extend(self, series: np.ndarray) -> None:
        """Take ``series`` (the whole series so far); only its samples not read yet are read."""
        if self._centre is None:
            if len(series) < self._centred_on:
                return  # not enough to centre on yet: read from the start next time
            head = series[self.start : self._centred_on]
            head = head[np.isfinite(head)]
            self._centre = float(head.mean()) if head.size else 0.0
        begin, end = max(self._seen, self.start), len(series)
        if end <= begin:
            return
        new = series[begin:end] - self._centre
        finite = np.isfinite(new)
        new = np.where(finite, new, 0.0)
        running = [np.cumsum(finite), np.cumsum(new), np.cumsum(new * new)]  # count, sum, squares
        picks = self._picks[(self._picks > begin) & (self._picks <= end)]
        if picks.size:
            at = picks - begin - 1
            count, total, squares = (r[at] + carried for r, carried in zip(running, self._totals))
            with np.errstate(invalid="ignore", divide="ignore"):
                mean = total / count
                var = np.maximum(squares / count - mean * mean, 0.0)
            keep = count >= 2
            self._k.append(picks[keep])
            self._std.append(np.sqrt(var[keep]))
        self._totals = self._totals + np.array([r[-1] for r in running])
        self._seen = end

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """(k, std) read so far: k the exclusive end sample, std in the series' units."""
        if not self._k:
            return np.empty(0), np.empty(0)
        return np.concatenate(self._k), np.concatenate(self._std)


class OutputPreview:
    """One output's preview curve and running 1-sigma, built block by block (see the module docstring).

    Parameters
    ----------
    samples : int
        The record's length N.
    rate_hz : float
        Sample rate, Hz (the curve's x is time in s).
    warmup : int
        Warm-up samples (left out of the running 1-sigma and of :meth:`range_after`).
    """

    def __init__(self, samples: int, rate_hz: float, warmup: int) -> None:
        self.bin = max(1, -(-samples // PREVIEW_BINS)) if samples > 2 * PREVIEW_BINS else 1
        self.rate_hz = float(rate_hz)
        self.warmup = warmup
        self.running = RunningSums(samples, warmup)
        self._done = 0  # samples binned so far (whole bins)
        self._t: list[np.ndarray] = []
        self._y: list[np.ndarray] = []
        self._lo, self._hi = np.inf, -np.inf  # of the finite values binned after the warm-up

    def extend(self, series: np.ndarray) -> None:
        """Take the output so far (deg/s): bin its whole bins not binned yet, extend the running sums."""
        self.running.extend(series)
        whole = (len(series) // self.bin) * self.bin
        if whole <= self._done:
            return
        new = np.asarray(series[self._done : whole], dtype=float)
        starts = np.arange(self._done, whole, self.bin)
        if self.bin == 1:
            t, y = starts / self.rate_hz, new
        else:
            bins = new.reshape(-1, self.bin)
            t = np.repeat(starts, 2) + np.tile([0.0, self.bin / 2.0], starts.size)
            t /= self.rate_hz
            y = np.column_stack([np.fmin.reduce(bins, axis=1), np.fmax.reduce(bins, axis=1)]).ravel()
        after = y[np.repeat(starts, 2 if self.bin > 1 else 1) >= self.warmup]
        after = after[np.isfinite(after)]
        if after.size:
            self._lo, self._hi = min(self._lo, float(after.min())), max(self._hi, float(after.max()))
        self._t.append(t)
        self._y.append(y)
        self._done = whole

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """(t [s], rate [deg/s]) of the preview so far."""
        if not self._t:
            return np.empty(0), np.empty(0)
        return np.concatenate(self._t), np.concatenate(self._y)

    def range_after(self) -> tuple[float, float] | None:
        """(min, max) of the values binned after the warm-up (whole bins), None when none yet."""
        return None if self._lo > self._hi else (self._lo, self._hi)
