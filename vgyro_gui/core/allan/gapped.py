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
        self._fast = [np.empty(min(_CHUNK, values.size)) for _ in range(2)]
        self._halves = [np.empty(2 * _CHUNK) for _ in range(4)]  # (means, counts) x 2

    def sum_of_squares(self, m: int) -> tuple[float, int]:
        """``(sum of (ybar2 - ybar1)**2 * m**2 over the used terms, number of used terms)`` at ``m``.

        The factor ``m**2`` makes the sum comparable with the gap-free ``sum((x2 - 2 x1 + x0)**2)``.
        Each window mean ``ybar`` (over ``[j, j + m)``) is computed once: for ``m`` below the chunk
        length the means of a chunk's terms and of the chunk ``m`` further on are one contiguous
        block; for longer ``m`` the chunks are walked in steps of ``m``, so a chunk's second windows
        are the next one's first.
        """
        terms = self.phase.size - 2 * m
        if m < _CHUNK:
            return self._contiguous(m, terms)
        return self._strided(m, terms)

    def _means(self, start: int, stop: int, m: int, means: np.ndarray, counts: np.ndarray) -> float:
        """Window means and counts for windows ``[j, j + m)``, j in [start, stop), into the buffers;
        returns the smallest count."""
        x, c = self.phase, self.count
        size = stop - start
        u, n = means[:size], counts[:size]
        np.subtract(x[start + m : stop + m], x[start:stop], out=u)
        np.subtract(c[start + m : stop + m], c[start:stop], out=n)
        with np.errstate(divide="ignore", invalid="ignore"):  # empty windows: never used
            np.divide(u, n, out=u)
        return float(n.min())

    def _terms(self, first, second, n1, n2, low: float, need: float) -> tuple[float, int]:
        """Sum of ``(second - first)**2`` over the terms whose windows both hold ``need`` samples
        (``low``: the smallest count among them)."""
        d = self._fast[0][: first.size]
        np.subtract(second, first, out=d)
        np.multiply(d, d, out=d)
        if low >= need:  # every term of the block counts
            return float(np.add.reduce(d)), int(d.size)
        ok = (n1 >= need) & (n2 >= need)
        return float(np.add.reduce(d, where=ok)), int(np.count_nonzero(ok))

    def _clean(self, start: int, stop: int, m: int) -> bool:
        """Whether no sample is missing in the span of terms start..stop-1."""
        return self.count[stop - 1 + 2 * m] - self.count[start] == stop - 1 + 2 * m - start

    def _contiguous(self, m: int, terms: int) -> tuple[float, int]:
        x = self.phase
        need = MIN_PRESENT * m
        total, used = 0.0, 0
        means, counts = self._halves[0], self._halves[1]
        a, b = self._fast
        for start in range(0, terms, _CHUNK):
            stop = min(start + _CHUNK, terms)
            size = stop - start
            if self._clean(start, stop, m):  # the gap-free formula, as allan_deviation's
                u, v = a[:size], b[:size]
                np.subtract(x[start + 2 * m : stop + 2 * m], x[start + m : stop + m], out=u)
                np.subtract(x[start + m : stop + m], x[start:stop], out=v)
                np.subtract(u, v, out=u)
                np.multiply(u, u, out=u)
                total += float(np.add.reduce(u)) / (m * m)
                used += size
                continue
            low = self._means(start, stop + m, m, means, counts)
            part, count = self._terms(
                means[:size], means[m : m + size], counts[:size], counts[m : m + size], low, need
            )
            total += part
            used += count
        return total * m * m, used

    def _strided(self, m: int, terms: int) -> tuple[float, int]:
        need = MIN_PRESENT * m
        total, used = 0.0, 0
        for offset in range(0, m, _CHUNK):
            length = min(_CHUNK, m - offset)
            first = self._halves[0], self._halves[1]
            second = self._halves[2], self._halves[3]
            start = offset
            if start >= terms:
                break
            low1 = self._means(start, min(start + length, terms), m, *first)
            while start < terms:
                size = min(start + length, terms) - start
                low2 = self._means(start + m, start + m + size, m, *second)
                part, count = self._terms(
                    first[0][:size], second[0][:size], first[1][:size], second[1][:size],
                    min(low1, low2), need,
                )  # fmt: skip
                total += part
                used += count
                first, second = second, first  # the second windows are the next terms' first
                low1 = low2
                start += m
        return total * m * m, used
