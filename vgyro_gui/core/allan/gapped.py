"""The overlapping Allan variance of rate data with missing samples (NaN), as Stable32 treats gaps.

A recording with gaps is put on its regular sample grid with NaN for the missing samples (see
``io.loader.Recording.on_grid``). Each overlapping term compares the rate averaged over two adjacent
windows of ``m`` grid samples; with gaps, each window's average is taken **over the samples present
in it**, and a term is used when both windows have at least :data:`MIN_PRESENT` of their samples::

    AVAR(m tau0) = sum_used (ybar2 - ybar1)**2 / (2 n_used)

``n_used`` is the ``n`` reported for that tau. On data without a missing sample this is the ordinary
overlapping estimator term by term (every window is full), and ``allan_deviation`` takes its
ordinary path there, so the numbers are identical.

Bias. A window with ``c < m`` present samples averages white noise over ``c`` samples, so its term's
expectation is ``sigma**2 (1/c1 + 1/c2) / 2`` instead of ``sigma**2 / m``: for white rate noise the
variance is biased up by the mean of ``(m/2)(1/c1 + 1/c2) - 1`` over the used terms, about the
fraction of samples missing from the windows (0.1 % loss: +0.1 % in AVAR, +0.05 % in ADEV). Terms
with a window less than 90 % full are skipped rather than averaged: that bounds the white-noise
factor of any used term at (1/0.9 + 1)/2 = 1.056 and keeps each window's centre within m/20 of its
nominal place (which bounds the error for the slow noises, bias instability and rate random walk).
With 0.5 instead, 1 s bursts of loss biased the ADEV by +2.5 % at taus of 1-5 s; with 0.9 the
bias there is below the noise (0.1-0.2 %). At ``m = 1`` (and any m below 10) a term is used exactly
when its windows are complete, i.e. exactly the differences touching a gap are skipped.

Work: a chunk of terms whose whole span holds no missing sample takes the gap-free formula on the
zero-filled phase (the same few passes as without gaps); only chunks touching a gap take the
average-over-present route.
"""

from __future__ import annotations

import numpy as np

MIN_PRESENT = 0.9
"""Fewest samples present in each of a term's two windows, as a fraction of ``m``, for the term to count."""

_CHUNK = 1 << 15


class GappedPhase:
    """Zero-filled cumulative sums of rate samples with NaN for missing ones.

    Attributes
    ----------
    phase : ndarray (N + 1,)
        ``cumsum`` of the rate minus the mean of the present samples, 0 where missing (rate x samples).
    count : ndarray (N + 1,)
        ``cumsum`` of the presence (float64, exact below 2**53).
    present : int
        Number of present samples.
    """

    def __init__(self, values: np.ndarray) -> None:
        missing = np.isnan(values)
        self.present = int(values.size - np.count_nonzero(missing))
        mean = float(np.mean(values[~missing])) if self.present else 0.0
        filled = np.where(missing, 0.0, values - mean)
        self.phase = np.empty(values.size + 1)
        self.phase[0] = 0.0
        np.cumsum(filled, out=self.phase[1:])
        self.count = np.empty(values.size + 1)
        self.count[0] = 0.0
        np.cumsum(~missing, out=self.count[1:])
        self._buffers = [np.empty(min(_CHUNK, values.size)) for _ in range(4)]

    def sum_of_squares(self, m: int) -> tuple[float, int]:
        """``(sum of (ybar2 - ybar1)**2 * m**2 over the used terms, number of used terms)`` at ``m``.

        The factor ``m**2`` makes the sum comparable with the gap-free ``sum((x2 - 2 x1 + x0)**2)``.
        """
        x, c = self.phase, self.count
        terms = x.size - 2 * m
        need = MIN_PRESENT * m
        total, used = 0.0, 0
        a, b, ca, cb = self._buffers
        for start in range(0, terms, _CHUNK):
            stop = min(start + _CHUNK, terms)
            size = stop - start
            if c[stop - 1 + 2 * m] - c[start] == stop - 1 + 2 * m - start:  # no gap in this chunk's span
                u, v = a[:size], b[:size]
                np.subtract(x[start + 2 * m : stop + 2 * m], x[start + m : stop + m], out=u)
                np.subtract(x[start + m : stop + m], x[start:stop], out=v)
                np.subtract(u, v, out=u)
                np.multiply(u, u, out=u)
                total += float(np.add.reduce(u))
                used += size
                continue
            u, v, cu, cv = a[:size], b[:size], ca[:size], cb[:size]
            np.subtract(x[start + m : stop + m], x[start:stop], out=u)
            np.subtract(x[start + 2 * m : stop + 2 * m], x[start + m : stop + m], out=v)
            np.subtract(c[start + m : stop + m], c[start:stop], out=cu)
            np.subtract(c[start + 2 * m : stop + 2 * m], c[start + m : stop + m], out=cv)
            with np.errstate(divide="ignore", invalid="ignore"):  # empty windows: skipped below
                np.divide(u, cu, out=u)
                np.divide(v, cv, out=v)
            np.subtract(v, u, out=v)
            np.multiply(v, v, out=v)
            if min(float(cu.min()), float(cv.min())) >= need:  # every term of the chunk counts
                total += float(np.add.reduce(v)) * m * m
                used += size
                continue
            ok = np.minimum(cu, cv, out=cu) >= need  # both windows at least MIN_PRESENT full
            total += float(np.add.reduce(v, where=ok)) * m * m
            used += int(np.count_nonzero(ok))
        return total, used
