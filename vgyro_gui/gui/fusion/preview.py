"""What the Fusion tab draws of an output while its filters run, at a cost that does not grow with the
record, computed in the fusion's worker (:mod:`~vgyro_gui.gui.fusion.run_drawing`), not the GUI thread.

The filters hand over their outputs after every block (``core.fusion.options.PartialFusion``: about
45 blocks per filter on an 8 h record). Drawing the whole output so far each time cost the GUI thread
O(N) per block, so O(N^2 / block) over a run (25 s of an 8 h fusion, holding the GIL that the
filters' worker needs). :class:`OutputPreview` instead looks only at the samples that arrived since
the last block:

- the output goes into its :class:`~vgyro_gui.gui.fusion.peak_levels.PeakLevels` (each bin's minimum and
  maximum, the way pyqtgraph's "peak" downsampling draws it, so spikes stay visible), which the GUI
  thread reads for the bins in view while the worker extends them; the finished output is drawn from the
  same levels;
- the running 1-sigma is read at :func:`running_picks` (geometric in the samples since the warm-up,
  fixed by the record's length), from running sums carried over from block to block (read
  :data:`~vgyro_gui.gui.fusion.peak_levels.CHUNK` samples at a time, so that a 12 h record at 1 kHz
  needs no temporaries of its length).
"""

from __future__ import annotations

import numpy as np

from vgyro_gui.gui.fusion.peak_levels import CHUNK, PeakLevels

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

    def extend(self, series) -> None:
        """Take ``series`` (the whole series so far: an array, or anything with ``len`` and slices);
        only its samples not read yet are read, :data:`CHUNK` at a time."""
        if self._centre is None:
            if len(series) < self._centred_on:
                return  # not enough to centre on yet: read from the start next time
            head = np.asarray(series[self.start : self._centred_on], dtype=float)
            head = head[np.isfinite(head)]
            self._centre = float(head.mean()) if head.size else 0.0
        for begin in range(max(self._seen, self.start), len(series), CHUNK):
            end = min(len(series), begin + CHUNK)
            self._add(np.asarray(series[begin:end], dtype=float), begin)

    def _add(self, block: np.ndarray, begin: int) -> None:
        """The samples ``begin`` to ``begin + len(block)`` (the next ones) into the sums and the picks.

        The sums are taken between the picks in the block (``reduceat``: a few segments), not as running
        sums of every sample (three ``cumsum`` of the block's length: 10x the time)."""
        size = block.size
        new = block - self._centre
        finite = np.isfinite(new)
        every = bool(finite.all())
        if not every:
            new[~finite] = 0.0
        picks = self._picks[(self._picks > begin) & (self._picks <= begin + size)]
        ends = picks - begin  # exclusive, within the block
        cuts = np.concatenate(([0], ends[ends < size]))  # the segments' starts; the last runs to the end
        counts = np.diff(np.append(cuts, size)) if every else np.add.reduceat(finite, cuts, dtype=np.int64)
        segments = (counts, np.add.reduceat(new, cuts), np.add.reduceat(new * new, cuts))
        count, total, squares = (np.cumsum(s) + carried for s, carried in zip(segments, self._totals))
        if picks.size:
            at = slice(0, picks.size)
            with np.errstate(invalid="ignore", divide="ignore"):
                mean = total[at] / count[at]
                var = np.maximum(squares[at] / count[at] - mean * mean, 0.0)
            keep = count[at] >= 2
            self._k.append(picks[keep])
            self._std.append(np.sqrt(var[keep]))
        self._totals = np.array([count[-1], total[-1], squares[-1]], dtype=float)
        self._seen = begin + size

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """(k, std) read so far: k the exclusive end sample, std in the series' units."""
        if not self._k:
            return np.empty(0), np.empty(0)
        return np.concatenate(self._k), np.concatenate(self._std)


class OutputPreview:
    """One output's levels, running 1-sigma and range after the warm-up, built block by block (see the module
    docstring).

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
        self.levels = PeakLevels(samples, rate_hz)
        self.warmup = warmup
        self.running = RunningSums(samples, warmup)
        self._lo, self._hi = np.inf, -np.inf  # of the finite values read after the warm-up

    def extend(self, series: np.ndarray) -> None:
        """Take the output so far (deg/s): its samples not read yet into the levels, the running sums
        and the range after the warm-up."""
        begin = max(self.levels.seen, self.warmup)
        self.levels.extend(series)
        self.running.extend(series)
        for a in range(begin, self.levels.seen, CHUNK):
            after = np.asarray(series[a : min(self.levels.seen, a + CHUNK)], dtype=float)
            lo, hi = float(np.fmin.reduce(after)), float(np.fmax.reduce(after))  # NaN only if all are
            if lo == lo:
                self._lo, self._hi = min(self._lo, lo), max(self._hi, hi)

    def range_after(self) -> tuple[float, float] | None:
        """(min, max) of the values read after the warm-up, None when none yet."""
        return None if self._lo > self._hi else (self._lo, self._hi)
