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
average-over-present route, which costs three passes for the window means and two for the terms.
The skipped terms are not found by testing every window: they follow from the sorted list of
missing samples (runs of gaps closer than ``m``), in O(missing samples) per tau, and are zeroed as
ranges. Both cumulative sums are built in place: on a busy machine the page faults of a fresh
80 MB array (10**7 samples) cost more than the arithmetic on it.
"""

from __future__ import annotations

import numpy as np

MIN_PRESENT = 0.9
"""Fewest samples present in each of a term's two windows, as a fraction of ``m``, for the term to count."""

_CHUNK = 1 << 15
_FEW_RANGES = 16  # skipped ranges in a chunk up to which slices are cheaper than an index array


def _merged(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-open ranges ``[low, high)`` sorted by both ends, joined where they overlap or touch."""
    if low.size == 0:
        return low, high
    heads = np.flatnonzero(np.concatenate([[True], low[1:] > high[:-1]]))
    tails = np.concatenate([heads[1:] - 1, [low.size - 1]])
    return low[heads], high[tails]


def _clipped_union(low: np.ndarray, high: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """The union of half-open ranges ``[low, high)`` within ``[0, size)``, as :func:`_merged` gives."""
    np.clip(low, 0, size, out=low)
    np.clip(high, 0, size, out=high)
    keep = high > low
    order = np.argsort(low[keep], kind="stable")  # a few sorted runs: a merge
    return _merged(low[keep][order], np.maximum.accumulate(high[keep][order]))


def ranges_mask(ranges: tuple[np.ndarray, np.ndarray], size: int) -> np.ndarray:
    """Boolean array of ``size``, True inside the disjoint, non-touching ranges ``[start, stop)``."""
    marks = np.zeros(size + 1, dtype=np.int8)
    marks[ranges[0]] = 1
    marks[ranges[1]] -= 1
    return np.cumsum(marks[:-1], dtype=np.int8).astype(bool)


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
    gaps : ndarray of int
        Indices of the missing samples, sorted.
    """

    def __init__(self, values: np.ndarray) -> None:
        # Both sums are built in place in their own arrays: a fresh 80 MB array costs more in page
        # faults than the arithmetic on it, so no other array of the record's length is allocated.
        missing = np.isnan(values)
        self.count = np.empty(values.size + 1)
        self.count[0] = 0.0
        present = self.count[1:]
        np.logical_not(missing, out=present)  # 1.0 where present
        gaps = np.flatnonzero(missing)
        del missing
        self.present = int(values.size - gaps.size)
        self.phase = np.empty(values.size + 1)
        self.phase[0] = 0.0
        filled = self.phase[1:]
        np.copyto(filled, values)
        filled[gaps] = 0.0
        mean = float(np.add.reduce(filled)) / self.present if self.present else 0.0
        np.subtract(filled, mean, out=filled)
        filled[gaps] = 0.0
        np.cumsum(filled, out=filled)
        np.cumsum(present, out=present)  # exact: integers below 2**53
        self.gaps = gaps
        self._fast = [np.empty(min(_CHUNK, values.size)) for _ in range(2)]
        self._halves = [np.empty(2 * _CHUNK) for _ in range(4)]  # (means, counts) x 2

    def sum_of_squares(self, m: int) -> tuple[float, int]:
        """``(sum of (ybar2 - ybar1)**2 * m**2 over the used terms, number of used terms)`` at ``m``.

        The factor ``m**2`` makes the sum comparable with the gap-free ``sum((x2 - 2 x1 + x0)**2)``.
        Each window mean ``ybar`` (over ``[j, j + m)``) is computed once: for ``m`` below the chunk
        length the means of a chunk's terms and of the chunk ``m`` further on are one contiguous
        block; for longer ``m`` the chunks are walked in steps of ``m``, so a chunk's second windows
        are the next one's first. The unused terms are found from the list of missing samples
        (:meth:`unused_terms`), not by testing every window.
        """
        terms = self.phase.size - 2 * m
        skip = self.unused_terms(m)
        used = terms - int(np.sum(skip[1] - skip[0]))
        with np.errstate(divide="ignore", invalid="ignore"):  # empty windows: never used
            walk = self._contiguous if m < _CHUNK else self._strided
            return walk(m, terms, skip), used

    def allowed_missing(self, m: int) -> int:
        """Most samples a window of ``m`` may miss and still count (at least :data:`MIN_PRESENT` full)."""
        need = MIN_PRESENT * m
        k = max(0, int(m - need) - 1)
        while float(m - (k + 1)) >= need:
            k += 1
        return k

    def bad_windows(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """Sorted, disjoint half-open ranges ``[start, stop)`` of the under-filled windows of ``m``.

        A window ``[j, j + m)`` is under-filled when it holds ``t = allowed_missing(m) + 1`` missing
        samples, i.e. when for some run of ``t`` consecutive gaps ``g[i] .. g[i + t - 1]`` spanning
        less than ``m`` samples, ``g[i + t - 1] - m < j <= g[i]``. Work: O(number of missing samples).
        """
        g = self.gaps
        t = self.allowed_missing(m) + 1
        if g.size < t:
            return np.empty(0, np.int64), np.empty(0, np.int64)
        last, first = g[t - 1 :], g[: g.size - t + 1]
        close = last - first < m
        return _merged(last[close] - m + 1, first[close] + 1)

    def unused_terms(
        self, m: int, bands: tuple[tuple[int, int], ...] | None = None, terms: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Ranges ``[start, stop)`` (as :meth:`bad_windows`) of the terms skipped at ``m``.

        Term ``k`` uses the windows ``k + o`` for ``o`` in each band ``(first, last)`` (inclusive);
        it is skipped when one of them is under-filled. Default: the Allan variance's two windows,
        ``((0, 0), (m, m))``, and its ``N + 1 - 2m`` terms (``terms`` clips the ranges).
        """
        if bands is None:
            bands = ((0, 0), (m, m))
        if terms is None:
            terms = self.phase.size - 2 * m
        low, high = self.bad_windows(m)
        starts = np.concatenate([low - last for _, last in bands])
        stops = np.concatenate([high - first for first, _ in bands])
        return _clipped_union(starts, stops, terms)

    def window_means(self, m: int) -> np.ndarray:
        """Means over the present samples of every window ``[j, j + m)``, j = 0 .. N - m (a new
        array; an empty window's mean is not finite)."""
        x, c = self.phase, self.count
        means = x[m:] - x[:-m]
        with np.errstate(divide="ignore", invalid="ignore"):
            np.divide(means, c[m:] - c[:-m], out=means)
        return means

    def _means(self, start: int, stop: int, m: int, means: np.ndarray, counts: np.ndarray) -> None:
        """Means over the present samples of the windows ``[j, j + m)``, j in [start, stop), into
        ``means`` (``counts`` is work space); an empty window's mean is not finite (never used)."""
        x, c = self.phase, self.count
        size = stop - start
        u, n = means[:size], counts[:size]
        np.subtract(x[start + m : stop + m], x[start:stop], out=u)
        np.subtract(c[start + m : stop + m], c[start:stop], out=n)
        np.divide(u, n, out=u)

    def _terms(
        self, first: np.ndarray, second: np.ndarray, start: int, skip: tuple[np.ndarray, np.ndarray]
    ) -> float:
        """Sum of ``(second - first)**2`` over the terms ``start .. start + first.size - 1`` outside
        the ranges ``skip`` (see :meth:`unused_terms`)."""
        d = self._fast[0][: first.size]
        np.subtract(second, first, out=d)
        starts, stops = skip
        stop = start + d.size
        i0, i1 = np.searchsorted(stops, start, "right"), np.searchsorted(starts, stop, "left")
        if i1 - i0 > _FEW_RANGES:  # their indices without a loop: each run counts up from its start
            low = np.maximum(starts[i0:i1], start) - start
            lengths = np.minimum(stops[i0:i1], stop) - start - low
            offsets = np.repeat(low - np.cumsum(lengths) + lengths, lengths)
            d[offsets + np.arange(int(lengths.sum()))] = 0.0
        else:
            for low, high in zip(starts[i0:i1].tolist(), stops[i0:i1].tolist()):
                d[max(low, start) - start : min(high, stop) - start] = 0.0
        return float(np.einsum("i,i->", d, d))

    def _clean(self, start: int, stop: int, m: int) -> bool:
        """Whether no sample is missing in the span of terms start..stop-1."""
        return self.count[stop - 1 + 2 * m] - self.count[start] == stop - 1 + 2 * m - start

    def _contiguous(self, m: int, terms: int, skip: tuple[np.ndarray, np.ndarray]) -> float:
        x = self.phase
        total = 0.0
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
                continue
            self._means(start, stop + m, m, means, counts)
            total += self._terms(means[:size], means[m : m + size], start, skip)
        return total * m * m

    def _strided(self, m: int, terms: int, skip: tuple[np.ndarray, np.ndarray]) -> float:
        total = 0.0
        for offset in range(0, min(m, terms), _CHUNK):
            length = min(_CHUNK, m - offset)
            first = self._halves[0], self._halves[1]
            second = self._halves[2], self._halves[3]
            start = offset
            self._means(start, min(start + length, terms), m, *first)
            while start < terms:
                size = min(start + length, terms) - start
                self._means(start + m, start + m + size, m, *second)
                total += self._terms(first[0][:size], second[0][:size], start, skip)
                first, second = second, first  # the second windows are the next terms' first
                start += m
        return total * m * m
