"""A long series' minima and maxima over bins of 1, 2, 4, ... times ``base`` samples, to draw it at any
zoom in about two points a pixel.

Handed a curve of 2.88e6 samples (8 h at 100 Hz), pyqtgraph's own "peak" downsampling reads the whole
array at every change of the view (measured: the Fusion tab's drift page, drawn once a run, cost the GUI
thread 1.8 s, and the finished run's curves 1.1 s, for 8 h x 3; the GUI thread holds the GIL the filters
need). :class:`PeakLevels` is built once, where the series is computed (the fusion's worker), block by
block as it arrives; drawing then reads only the bins in view (:meth:`PeakLevels.view`): the coarsest
level with at least one bin a pixel, each bin's minimum and maximum one after the other (as pyqtgraph's
"peak" mode draws them), so that a one-sample spike shows at every zoom.

``base`` is 1 for series of up to :data:`FINE_BINS` samples (drawn as they are when zoomed in) and the
least that keeps at most :data:`FINE_BINS` bins for longer ones: the levels hold at most ~4 x FINE_BINS
float32 values (4 MB) whatever the record's length, in place of the series (deg/s in float32: 7
significant digits, far below a pixel). Zoomed in past ``base`` samples a pixel, a long record shows
the envelope of ``base`` samples (8 h at 100 Hz: 11 samples, 0.11 s), not the samples themselves.
Missing samples (NaN) are left out of a bin; a bin with none present is NaN (the curve breaks there).

The GUI thread may :meth:`~PeakLevels.view` levels that the worker is still extending: :meth:`extend`
writes a level's new bins first and then their count, :meth:`view` reads the count first and then only
bins below it, and no array is ever reallocated; so a view sees complete bins only (under the GIL a
list item's assignment and read are atomic). The previews are drawn that way, with no copy.
"""

from __future__ import annotations

import numpy as np

#: most bins of the finest level (above it the bins hold several samples)
FINE_BINS = 2**18
#: samples read at a time (bounds the temporaries of a block)
CHUNK = 2**20
#: bins of fewer values than this are combined column by column: ``reduceat`` costs ~30 ns a bin, so below
#: it the columns' elementwise passes are faster (measured on 2^20 float64: bins of 2, 30 ms against 0.6;
#: of 11, 2.8 against 2.0; of 48, 0.7 against 3.8)
STRIDED_BINS_BELOW = 32


class PeakLevels:
    """The min/max levels of a series of ``samples`` samples at ``rate_hz`` whose first sample is at
    ``t0`` [s], filled by :meth:`extend` (see the module docstring)."""

    def __init__(self, samples: int, rate_hz: float, t0: float = 0.0, fine_bins: int = FINE_BINS) -> None:
        self.samples, self.rate_hz, self.t0 = int(samples), float(rate_hz), float(t0)
        self.base = max(1, -(-self.samples // fine_bins))
        self._lo: list[np.ndarray] = []
        self._hi: list[np.ndarray] = []
        bins = max(1, -(-self.samples // self.base))
        while True:
            self._lo.append(np.full(bins, np.nan, dtype=np.float32))
            self._hi.append(
                self._lo[-1] if self.base == 1 and not self._hi else np.full(bins, np.nan, np.float32)
            )
            if bins == 1:
                break
            bins = -(-bins // 2)
        self._done = [0] * len(self._lo)  # complete bins of each level
        self.seen = 0  # samples read

    @property
    def end_s(self) -> float:
        """Time just after the last sample, s."""
        return self.t0 + self.samples / self.rate_hz

    def extend(self, series: np.ndarray) -> None:
        """Read the samples of ``series`` (the series so far, deg/s) not read yet, in whole bins (the last,
        shorter bin once the series is complete)."""
        end = min(len(series), self.samples)
        whole = end if end == self.samples else (end // self.base) * self.base
        start = self._done[0] * self.base
        for a in range(start, whole, CHUNK - CHUNK % self.base):
            b = min(whole, a + CHUNK - CHUNK % self.base)
            block = np.asarray(series[a:b], dtype=np.float64)
            j = a // self.base
            if self.base == 1:
                self._lo[0][j : j + block.size] = block
            else:
                with np.errstate(invalid="ignore"):
                    lo, hi = _binned(np.fmin, block, self.base), _binned(np.fmax, block, self.base)
                self._lo[0][j : j + lo.size], self._hi[0][j : j + hi.size] = lo, hi
            self._done[0] = j + (lo.size if self.base > 1 else block.size)
        self.seen = max(self.seen, whole)
        self._propagate()

    def _propagate(self) -> None:
        """Fill each level's complete bins from the level below."""
        for k in range(len(self._lo) - 1):
            below = self._done[k]
            upto = len(self._lo[k + 1]) if below == len(self._lo[k]) else below // 2
            a = self._done[k + 1]
            if upto <= a:
                continue
            self._lo[k + 1][a:upto] = _binned(np.fmin, self._lo[k][2 * a : 2 * upto], 2)
            self._hi[k + 1][a:upto] = _binned(np.fmax, self._hi[k][2 * a : 2 * upto], 2)
            self._done[k + 1] = upto

    def view(self, x0: float, x1: float, pixels: int) -> tuple[np.ndarray, np.ndarray]:
        """``(t [s], y)`` to draw the complete bins between ``x0`` and ``x1`` [s] (one bin beyond each
        edge) at ``pixels`` across: the coarsest level with at least one bin a pixel in that span; each
        bin's minimum at its start and its maximum at its middle, or the samples themselves at base 1."""
        span = max(x1 - x0, 0.0) * self.rate_hz  # samples across the view
        level = int(np.floor(np.log2(max(span / (self.base * max(pixels, 1)), 1.0))))
        level = min(level, len(self._lo) - 1)
        size = self.base * 2**level  # samples a bin
        done = self._done[level]
        j0 = max(0, int(np.floor((x0 - self.t0) * self.rate_hz / size)) - 1)
        j1 = min(done, int(np.ceil((x1 - self.t0) * self.rate_hz / size)) + 1)
        if j1 <= j0:
            return np.empty(0), np.empty(0)
        starts = np.arange(j0, j1)
        if size == 1:
            return self.t0 + starts / self.rate_hz, self._lo[0][j0:j1].astype(np.float64)
        t = self.t0 + (np.repeat(starts * size, 2) + np.tile([0.0, size / 2.0], starts.size)) / self.rate_hz
        y = np.column_stack([self._lo[level][j0:j1], self._hi[level][j0:j1]]).ravel().astype(np.float64)
        return t, y


def _binned(combine: np.ufunc, values: np.ndarray, size: int) -> np.ndarray:
    """``combine`` (np.fmin, np.fmax) over each bin of ``size`` consecutive ``values``, the last bin
    shorter when they do not fill it. Bins of fewer than :data:`STRIDED_BINS_BELOW` values are combined
    column by column (one elementwise pass a column), larger ones by ``reduceat``."""
    if size >= STRIDED_BINS_BELOW:
        return combine.reduceat(values, np.arange(0, values.size, size))
    whole = values.size // size
    rows = values[: whole * size].reshape(whole, size)
    out = np.empty(-(-values.size // size), values.dtype)
    out[:whole] = rows[:, 0]
    for column in range(1, size):
        combine(out[:whole], rows[:, column], out=out[:whole])
    if whole < out.size:
        out[whole] = combine.reduce(values[whole * size :])
    return out
