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
        gaps = np.flatnonzero(missing)
        self.present = int(values.size - gaps.size)
        filled = values.copy()
        filled[gaps] = 0.0
        mean = float(np.add.reduce(filled)) / self.present if self.present else 0.0
        np.subtract(filled, mean, out=filled)
        filled[gaps] = 0.0
        self.phase = np.empty(values.size + 1)
        self.phase[0] = 0.0
        np.cumsum(filled, out=self.phase[1:])
        # count[k] = k - (missing samples before k): a step function, written by repeat (no cumsum)
        lost_before = np.repeat(
            np.arange(gaps.size + 1), np.diff(np.concatenate([[0], gaps + 1, [values.size + 1]]))
        )
        self.count = np.arange(values.size + 1, dtype=np.float64)
        np.subtract(self.count, lost_before, out=self.count)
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

    def _means(
        self, start: int, stop: int, m: int, means: np.ndarray, counts: np.ndarray
    ) -> np.ndarray | None:
        """Window means and counts for windows ``[j, j + m)``, j in [start, stop), into the buffers;
        returns a boolean mask of the windows under :data:`MIN_PRESENT` full (None: there are none)."""
        x, c = self.phase, self.count
        size = stop - start
        u, n = means[:size], counts[:size]
        np.subtract(x[start + m : stop + m], x[start:stop], out=u)
        np.subtract(c[start + m : stop + m], c[start:stop], out=n)
        with np.errstate(divide="ignore", invalid="ignore"):  # empty windows: never used
            np.divide(u, n, out=u)
        need = MIN_PRESENT * m
        if float(n.min()) >= need:
            return None
        return n < need

    def _terms(
        self, first: np.ndarray, second: np.ndarray, bad1: np.ndarray | None, bad2: np.ndarray | None
    ) -> tuple[float, int]:
        """Sum of ``(second - first)**2`` over the terms whose windows are both full enough (``bad1``,
        ``bad2``: masks of the first and second windows under MIN_PRESENT, None for none), and their
        number."""
        d = self._fast[0][: first.size]
        np.subtract(second, first, out=d)
        np.multiply(d, d, out=d)
        if bad1 is None and bad2 is None:
            return float(np.add.reduce(d)), int(d.size)
        bad = bad1 if bad2 is None else bad2 if bad1 is None else np.logical_or(bad1, bad2)
        np.copyto(d, 0.0, where=bad)
        return float(np.add.reduce(d)), int(d.size - np.count_nonzero(bad))

    def _clean(self, start: int, stop: int, m: int) -> bool:
        """Whether no sample is missing in the span of terms start..stop-1."""
        return self.count[stop - 1 + 2 * m] - self.count[start] == stop - 1 + 2 * m - start

    def _contiguous(self, m: int, terms: int) -> tuple[float, int]:
        x = self.phase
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
            bad = self._means(start, stop + m, m, means, counts)
            part, count = self._terms(
                means[:size],
                means[m : m + size],
                None if bad is None else bad[:size],
                None if bad is None else bad[m : m + size],
            )
            total += part
            used += count
        return total * m * m, used

    def _strided(self, m: int, terms: int) -> tuple[float, int]:
        total, used = 0.0, 0
        for offset in range(0, min(m, terms), _CHUNK):
            length = min(_CHUNK, m - offset)
            first = self._halves[0], self._halves[1]
            second = self._halves[2], self._halves[3]
            start = offset
            bad1 = self._means(start, min(start + length, terms), m, *first)
            while start < terms:
                size = min(start + length, terms) - start
                bad2 = self._means(start + m, start + m + size, m, *second)
                part, count = self._terms(
                    first[0][:size],
                    second[0][:size],
                    None if bad1 is None else bad1[:size],
                    None if bad2 is None else bad2[:size],
                )
                total += part
                used += count
                first, second = second, first  # the second windows are the next terms' first
                bad1 = bad2
                start += m
        return total * m * m, used
