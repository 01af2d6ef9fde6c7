"""The overlapping Allan variance of rate data with missing samples (NaN), as Stable32 treats gaps.

A recording with gaps is put on its regular sample grid with NaN for the missing samples (see
``core.recording.Recording.on_grid``). Each overlapping term compares the rate averaged over two adjacent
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

Work, per tau, in blocks of cache-sized chunks: each window's sum is one subtraction of the
zero-filled phase, computed once (a chunk's second windows are the next chunk's first); below
``m = 10``, where a window missing any sample is only ever in skipped terms, the sums are used as
they are (no division: m ybar = sum in every used term); from 10 on, a block whose windows are all
full is scaled by 1/m and any other is divided by the windows' counts (one more subtraction, of the
int32 cumulative presence, and the division). Then one subtraction for the terms, the skipped ones
set to 0, and a fused sum of squares: about the passes of the gap-free formula, plus the division.
The skipped terms are not found by testing every window: they follow from the sorted list of
missing samples (runs of gaps closer than ``m``), in O(missing samples) per tau. Both cumulative
sums are built in place: on a busy machine the page faults of a fresh 80 MB array (10**7 samples)
cost more than the arithmetic on it. ``tests/benchmarks/bench_allan_gaps.py`` times it against
the gap-free path.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterator

import numpy as np

MIN_PRESENT = 0.9
"""Fewest samples present in each of a term's two windows, as a fraction of ``m``, for the term to count."""

_CHUNK = 1 << 15
_FEW_RANGES = 16  # skipped ranges per chunk up to which slices are cheaper than an index array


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


class GappedPhase:
    """Zero-filled cumulative sums of rate samples with NaN for missing ones.

    Parameters
    ----------
    values : ndarray (N,)
        Rate samples, NaN where missing (no infinities).
    missing : ndarray of bool (N,), optional
        ``np.isnan(values)``, if the caller has it already.

    Attributes
    ----------
    phase : ndarray (N + 1,)
        ``cumsum`` of the rate minus the mean of the present samples, 0 where missing (rate x samples).
    count : ndarray (N + 1,)
        ``cumsum`` of the presence (int32; int64 from 2**31 samples on).
    present : int
        Number of present samples.
    gaps : ndarray of int
        Indices of the missing samples, sorted.
    """

    def __init__(self, values: np.ndarray, missing: np.ndarray | None = None) -> None:
        # Both sums are built in place in their own arrays: a fresh 80 MB array costs more in page
        # faults than the arithmetic on it, so no other array of the record's length is allocated.
        if missing is None:
            missing = np.isnan(values)
        self.count = np.empty(values.size + 1, np.int32 if values.size < 2**31 else np.int64)
        self.count[0] = 0
        np.logical_not(missing, out=self.count[1:])  # 1 where present
        np.cumsum(self.count[1:], out=self.count[1:])
        gaps = np.flatnonzero(missing)
        self.present = int(values.size - gaps.size)
        mean = float(np.add.reduce(values, where=~missing)) / self.present if self.present else 0.0
        del missing
        self.phase = np.empty(values.size + 1)
        self.phase[0] = 0.0
        filled = self.phase[1:]
        np.subtract(values, mean, out=filled)
        filled[gaps] = 0.0
        np.cumsum(filled, out=filled)
        self.gaps = gaps
        heads = np.flatnonzero(np.diff(gaps, prepend=-2) > 1)  # runs of consecutive missing samples
        tails = np.append(heads[1:], gaps.size)[: heads.size] - 1
        self._runs = gaps[heads], gaps[tails] + 1
        self._windows = np.empty(min(2 * _CHUNK, values.size))  # work space of sum_of_squares
        self._work = np.empty(min(_CHUNK, values.size))  # the counts of a block, then the differences

    def sum_of_squares(self, m: int) -> tuple[float, int]:
        """``(sum of (ybar2 - ybar1)**2 * m**2 over the used terms, number of used terms)`` at ``m``.

        The factor ``m**2`` makes the sum comparable with the gap-free ``sum((x2 - 2 x1 + x0)**2)``.
        Each window mean ``ybar`` (over ``[j, j + m)``) is computed once, in blocks of at most
        :data:`_CHUNK` windows: for ``m`` below the chunk length a chunk's second windows are kept
        for the next chunk's first (:meth:`_rolling`); for longer ``m`` the chunks are walked in
        steps of ``m`` (:meth:`_strided`). The unused terms are found from the list of missing
        samples (:meth:`unused_terms`), not by testing every window, and set to 0 before squaring.
        """
        terms = self.phase.size - 2 * m
        skipped = self.skipped_terms(m)
        with np.errstate(divide="ignore", invalid="ignore"):  # empty windows: never used
            walk = self._rolling if m < _CHUNK else self._strided
            return walk(m, terms, skipped), terms - skipped.total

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
        if t == 1:  # any missing sample: the same ranges from the runs of consecutive gaps, fewer
            return _merged(self._runs[0] - m + 1, self._runs[1])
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

    def skipped_terms(
        self, m: int, bands: tuple[tuple[int, int], ...] | None = None, terms: int | None = None
    ) -> SkippedTerms:
        """The terms skipped at ``m`` (those of :meth:`unused_terms`), to set to 0 chunk by chunk."""
        if terms is None:
            terms = self.phase.size - 2 * m
        return SkippedTerms(self.unused_terms(m, bands, terms), terms)

    def window_means(self, m: int, low: int, high: int, out: np.ndarray) -> np.ndarray:
        """Means over the present samples of the windows ``[j, j + m)``, j in [low, high), into
        ``out[: high - low]``, returned (an empty window's mean is not finite)."""
        block = out[: high - low]
        with np.errstate(divide="ignore", invalid="ignore"):
            self._window_block(low, high, m, block, True)
        return block

    def lagged_means(
        self, m: int, begin: int, end: int, offset: int = 0
    ) -> Iterator[tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray]]]:
        """The window means at three lags, chunk by chunk over the terms ``begin .. end - 1``.

        Yields ``(start, (w0, w1, w2))``: ``wk[i]`` is the mean over the present samples of the
        window ``[j, j + m)``, ``j = start + offset + k m + i``, for at most :data:`_CHUNK` terms;
        views of work space, to be read only, valid until the next step. With ``2m`` up to the chunk
        length each window is computed once (a chunk's last 2m carried to the next); with longer
        ones each chunk takes three blocks of windows.
        """
        span = 2 * m
        if span <= _CHUNK:
            means = np.empty(min(_CHUNK, end - begin) + span)
            for start in range(begin, end, _CHUNK):
                size, low = min(_CHUNK, end - start), start + offset
                if start == begin:
                    self.window_means(m, low, low + size + span, means)
                else:  # the previous chunk was a full one, at least 2m long: no overlap
                    np.copyto(means[:span], means[_CHUNK : _CHUNK + span])
                    self.window_means(m, low + span, low + span + size, means[span:])
                yield start, (means[:size], means[m : m + size], means[span : span + size])
            return
        blocks = [np.empty(min(_CHUNK, end - begin)) for _ in range(3)]
        for start in range(begin, end, _CHUNK):
            size, low = min(_CHUNK, end - start), start + offset
            w0, w1, w2 = (
                self.window_means(m, low + k * m, low + k * m + size, b) for k, b in enumerate(blocks)
            )
            yield start, (w0, w1, w2)

    def _window_block(self, low: int, high: int, m: int, out: np.ndarray, divide: bool) -> None:
        """Window sums of ``[j, j + m)``, j in [low, high), into ``out``; with ``divide``, means over
        the samples present (not finite for an empty window, never used). Without it the sums stay
        sums: right where ``allowed_missing(m)`` is 0, since a window missing a sample is then only
        in skipped terms (and m ybar = sum in the others)."""
        x, c = self.phase, self.count
        np.subtract(x[low + m : high + m], x[low:high], out=out)
        if not divide:
            return
        if c[high - 1 + m] - c[low] == high - 1 + m - low:  # every window full: no count needed
            np.multiply(out, 1.0 / m, out=out)
            return
        counts = self._work[: high - low] if high - low <= self._work.size else np.empty(high - low)
        np.subtract(c[low + m : high + m], c[low:high], out=counts)
        np.divide(out, counts, out=out)

    def _square_sum(self, first: np.ndarray, second: np.ndarray, start: int, skipped: SkippedTerms) -> float:
        """Sum of ``(second - first)**2`` over the terms ``start .. start + first.size - 1`` not skipped."""
        d = self._work[: first.size]
        np.subtract(second, first, out=d)
        skipped.zero(d, start)
        return float(np.einsum("i,i->", d, d))

    def _rolling(self, m: int, terms: int, skipped: SkippedTerms) -> float:
        """The sum for ``m`` below the chunk length: chunk ``[s, s + size)`` of terms uses the windows
        ``[s, s + m + size)``; the last ``m`` of them are the next chunk's first ones, carried over."""
        divide = self.allowed_missing(m) > 0
        means = self._windows[: _CHUNK + m]
        self._window_block(0, m, m, means[:m], divide)
        total = 0.0
        for start in range(0, terms, _CHUNK):
            size = min(_CHUNK, terms - start)
            if start:  # the previous chunk was a full one, longer than m: no overlap
                np.copyto(means[:m], means[_CHUNK : _CHUNK + m])
            self._window_block(start + m, start + m + size, m, means[m : m + size], divide)
            total += self._square_sum(means[:size], means[m : m + size], start, skipped)
        return total * m * m if divide else total

    def _strided(self, m: int, terms: int, skipped: SkippedTerms) -> float:
        """The sum for ``m`` of at least the chunk length: chunks of terms ``m`` apart, so that one
        chunk's second windows are the next one's first."""
        total = 0.0
        for offset in range(0, min(m, terms), _CHUNK):
            length = min(_CHUNK, m - offset)
            first, second = self._windows[:_CHUNK], self._windows[_CHUNK:]
            start = offset
            self._window_block(
                start, min(start + length, terms), m, first[: min(length, terms - start)], True
            )
            while start < terms:
                size = min(start + length, terms) - start
                self._window_block(start + m, start + m + size, m, second[:size], True)
                total += self._square_sum(first[:size], second[:size], start, skipped)
                first, second = second, first  # the second windows are the next terms' first
                start += m
        return total * m * m


class SkippedTerms:
    """The terms skipped at one ``m`` (ranges ``[start, stop)`` from :meth:`GappedPhase.unused_terms`
    for ``terms`` terms), to set to 0 chunk by chunk with :meth:`zero`; ``total`` is their number. Set
    to 0: range by range where there are few per chunk (long ranges: bursts of loss),
    else by their indices (many short ranges: scattered single losses), found once per ``m``."""

    def __init__(self, ranges: tuple[np.ndarray, np.ndarray], terms: int) -> None:
        starts, stops = ranges
        lengths = stops - starts
        self.total = int(np.sum(lengths))
        self._index = self._starts = self._stops = None
        if lengths.size > _FEW_RANGES * (terms // _CHUNK + 1):  # each range counts up from its start
            self._index = np.repeat(starts - np.cumsum(lengths) + lengths, lengths)
            self._index += np.arange(self.total)
        else:
            self._starts, self._stops = starts.tolist(), stops.tolist()

    def zero(self, d: np.ndarray, start: int) -> None:
        """Set to 0 the skipped ones among the terms ``start .. start + d.size - 1``, held in ``d``."""
        stop = start + d.size
        if self._index is not None:
            low, high = np.searchsorted(self._index, (start, stop)).tolist()
            d[self._index[low:high] - start] = 0.0
            return
        assert self._starts is not None and self._stops is not None  # set whenever _index is None
        first, last = bisect.bisect_right(self._stops, start), bisect.bisect_left(self._starts, stop)
        for low, high in zip(self._starts[first:last], self._stops[first:last]):
            d[max(low, start) - start : min(high, stop) - start] = 0.0
