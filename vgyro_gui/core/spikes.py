"""Isolated outliers (spikes) in gyro rates: found with a robust rule, reported, removed on request.

Rule: a sample is a spike when it deviates from the running median of the :data:`WINDOW` - 1 samples
around it (itself left out, so that residual is Gaussian for Gaussian noise: the sample and the
median of its neighbours are independent; with the sample in, the residual's centre is squeezed
and its MAD underestimates its tails, 15 false spikes per 10^6 instead of 0.6) by more than
:data:`K_SIGMA` robust sigmas. The robust sigma of a sample is the largest of

- the recording's: 1.4826 x the median absolute residual (the standard deviation for Gaussian noise,
  untouched by a few spikes),
- its neighbourhood's: the same over the :data:`WINDOW` residuals around it (so motion, whose
  residuals are all large, raises the bar locally instead of being flagged; one spike does not
  move that median), and
- the quantum ``q``: the smallest step between consecutive samples (for quantized output whose
  residuals are mostly 0, where the median absolute residual is 0).

The threshold is ``K_SIGMA`` of those sigmas plus one quantum: rounding the sample and the median
each move a residual by up to ``q / 2`` (for unquantized data ``q`` is negligible).

A band-limited output (a decimated or filtered one: a phone's gyro, a sensor's own low-pass) needs a
second condition. The median is not a linear filter: on a smooth signal it follows the slopes
exactly (residual 0) and cuts the tops of the wiggles, so the residuals are mostly tiny with heavy
tails and their MAD says nothing about those tails (a 5 Hz low-pass of a 100 Hz ADIS16405 record
had 2 % of its samples flagged). So a spike must also stand out from the *mean* of the same
neighbours by ``K_SIGMA`` robust sigmas of that linear residual (plus a quantum), measured over the
recording. The linear residual is a fixed filter of the noise, so for Gaussian noise of any
spectrum, whatever the output filter, it is Gaussian and its MAD gives its sigma: at most 5.7e-7 false
spikes per sample, as for white noise. A real spike of a run of ``k <= 5`` samples stands out of
that mean by at least ``(1 - (k - 1) / 10)`` of its size; the median keeps the rule blind to the
neighbours' own spikes and to motion.

Why k = 5: for Gaussian residuals ``P(|z| > 5) = 5.7e-7``, so about 0.6 false spikes per 10^6
clean samples (k = 4.89 would give exactly 1e-6, the margin covers the spread of the sigma
estimates). The window of 11 samples lets runs of up to 5 outlying samples stand out; longer
excursions move the median and are not spikes. Motion is not noise: fast manoeuvres can still be
flagged (the note says where); the analysis is meant for static stretches
(:mod:`vgyro_gui.core.motion` reports the motion). Nothing here was tuned on a recording
(tests/core/test_spikes.py checks it on the real MIMU4444 static stretches; measured for issue 27:
none in 648,120 MIMU4444 static samples, 0 to 1e-6 per sample on six 3 h ADIS16405 records, 7e-7 on
one of them low-passed to 5 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

K_SIGMA = 5.0
WINDOW = 11
_MAD_TO_SIGMA = 1.4826
#: times listed in a note at most
NOTE_TIMES = 5


@dataclass(frozen=True)
class Spikes:
    """The spikes of an array of gyros.

    Attributes
    ----------
    rows : ndarray of int (S,)
        Row (sample index) of each spike, in row order (a row may appear once per gyro).
    gyros : ndarray of int (S,)
        Gyro column of each.
    deviations : ndarray (S,)
        Deviation from the running median, deg/s.
    threshold : ndarray (S,)
        The ``K_SIGMA`` robust sigmas it exceeded, deg/s.
    """

    rows: np.ndarray
    gyros: np.ndarray
    deviations: np.ndarray
    threshold: np.ndarray

    @property
    def count(self) -> int:
        return int(self.rows.size)

    def only(self, rows: np.ndarray) -> Spikes:
        """The spikes in the ``rows`` (boolean, one per row of the data searched)."""
        keep = np.asarray(rows, dtype=bool)[self.rows]
        return Spikes(self.rows[keep], self.gyros[keep], self.deviations[keep], self.threshold[keep])

    def mask(self, shape: tuple[int, int]) -> np.ndarray:
        """Boolean (N, n) array, True at the spikes."""
        out = np.zeros(shape, dtype=bool)
        out[self.rows, self.gyros] = True
        return out

    def note(self, t: np.ndarray, names: tuple[str, ...], removed: bool, unit: str = "deg/s") -> str:
        """'3 spikes ...: largest 50 deg/s (g1 at t = 12.3 s); at t = ...' for the user (``unit``: the
        samples', m/s^2 for accelerometers)."""
        if not self.count:
            return ""
        big = int(np.argmax(np.abs(self.deviations)))
        order = np.argsort(-np.abs(self.deviations))[:NOTE_TIMES]
        times = ", ".join(f"{t[self.rows[i]]:.3f} s ({names[self.gyros[i]]})" for i in sorted(order))
        what = "removed as gaps (--despike)" if removed else "kept as recorded (--despike removes them)"
        return (
            f"{self.count} spike{'s' if self.count > 1 else ''} (more than {K_SIGMA:g} robust sigmas off "
            f"the median of the {WINDOW - 1} samples around): largest {self.deviations[big]:+.4g} {unit} "
            f"({names[self.gyros[big]]} at t = {t[self.rows[big]]:.3f} s); "
            f"{'largest ' if self.count > NOTE_TIMES else ''}at t = {times}; {what}"
        )


def quantum(x: np.ndarray) -> float:
    """Smallest positive step between consecutive samples of ``x`` (0 if it never changes): the
    quantum of quantized output (a one-step change is all but certain in any real record), a
    negligible number for unquantized data; O(N), no sort, a block of steps at a time (no array of
    the record's length)."""
    smallest = np.inf
    for start in range(0, max(len(x) - 1, 0), _STEP_BLOCK):
        steps = np.diff(x[start : start + _STEP_BLOCK + 1])
        np.abs(steps, out=steps)
        smallest = min(smallest, float(np.min(steps, where=steps > 0, initial=np.inf)))
    return smallest if np.isfinite(smallest) else 0.0


#: steps of :func:`quantum` taken at a time (0.5 MB)
_STEP_BLOCK = 1 << 16


_SORT_FIVE = ((0, 1), (3, 4), (2, 4), (2, 3), (0, 3), (0, 2), (1, 4), (1, 3), (1, 2))
"""A sorting network of 5 lines: (i, j) puts the min on line i, the max on line j."""
_CHUNK = 8192  # samples per pass: the work lines stay in cache


def sort_five(lines: list[np.ndarray], spare: np.ndarray) -> None:
    """Sort 5 equal arrays element-wise in place by :data:`_SORT_FIVE` (``spare``: one more array of
    that size; the list's arrays are swapped with it on the way, so read them from the list)."""
    for i, j in _SORT_FIVE:
        np.minimum(lines[i], lines[j], out=spare)
        np.maximum(lines[i], lines[j], out=lines[j])
        lines[i], spare = spare, lines[i]


def middle_pair(a: list[np.ndarray], b: list[np.ndarray], out: np.ndarray, work: np.ndarray) -> None:
    """``out`` = 5th + 6th smallest of the union of two element-wise sorted 5-lists ``a`` and ``b``.

    The k-th smallest of two sorted lists is the least, over how many ``j`` come from ``a``, of
    ``max(a[j - 1], b[k - j - 1])``: for k = 5, ``min(b4, a4, max(a0, b3), ..., max(a3, b0))``; for
    k = 6, ``min(max(a0, b4), ..., max(a4, b0))``. ``work``: one more array of that size.
    """
    fifth = out
    np.minimum(a[4], b[4], out=fifth)
    for j in range(4):
        np.maximum(a[j], b[3 - j], out=work)
        np.minimum(fifth, work, out=fifth)
    sixth = np.maximum(a[0], b[4])
    for j in range(1, 5):
        np.maximum(a[j], b[4 - j], out=work)
        np.minimum(sixth, work, out=sixth)
    np.add(fifth, sixth, out=out)


def neighbour_median(x: np.ndarray) -> np.ndarray:
    """Median of the ``WINDOW - 1`` samples around each sample, itself left out (ends: repeated).

    The mean of the 5th and 6th smallest of the 10 neighbours: each run of 5 samples is sorted once
    by a network of minima and maxima (it is the left half of one sample's neighbours and the right
    half of another's), then the two sorted halves give the middle pair by :func:`middle_pair`;
    about 40 vectorised passes over cache-sized chunks, no sort, the very values a rank filter
    gives. (Written for :data:`WINDOW` = 11: two halves of 5.)
    """
    h = WINDOW // 2
    out = np.empty(x.size)
    span = min(_CHUNK, x.size) + h + 1
    work = np.empty((h + 2, span))
    for start in range(0, x.size, _CHUNK):
        size = min(_CHUNK, x.size - start)
        lines = [row[: size + h + 1] for row in work[:h]]
        for r, line in enumerate(lines):  # runs of 5 starting at start .. start + size + 5
            np.copyto(line, _padded(x, start + r, start + r + size + h + 1))
        sort_five(lines, work[h][: size + h + 1])
        left = [line[:size] for line in lines]  # samples i - 5 .. i - 1
        right = [line[h + 1 : h + 1 + size] for line in lines]  # samples i + 1 .. i + 5
        middle_pair(left, right, out[start : start + size], work[h + 1][:size])
    np.divide(out, 2.0, out=out)
    return out


def median(values: np.ndarray) -> float:
    """``np.median`` of 1-D finite ``values``, the same number, without a partition of all of them.

    The two middle order statistics are bracketed by quantiles of an evenly strided subsample
    (``values[::stride]``, about 10**4 points, +-3 % in rank: some 6 sampling sigmas); when the
    bracket holds them (counted exactly), only the values inside it are partitioned. Otherwise (a
    pathological order of the values) it falls back to ``np.median``.
    """
    size = values.size
    stride = size // 10_000
    if stride < 4:
        return float(np.median(values))
    sample = np.sort(values[::stride])
    low, high = sample[int(0.47 * sample.size)], sample[int(0.53 * sample.size)]
    below = int(np.count_nonzero(values < low))
    inside = values[(values >= low) & (values <= high)]
    first, second = (size - 1) // 2 - below, size // 2 - below
    if first < 0 or second >= inside.size:
        return float(np.median(values))
    middle = np.partition(inside, (first, second))
    return float(middle[first]) if first == second else float((middle[first] + middle[second]) / 2.0)


def _padded(x: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Samples ``start:stop`` of ``x`` padded by ``WINDOW // 2`` repeated end samples on each side
    (``np.pad(x, WINDOW // 2, mode="edge")[start:stop]``), without the padded copy: a view inside."""
    h = WINDOW // 2
    if start >= h and stop <= x.size + h:
        return x[start - h : stop - h]
    return x[np.clip(np.arange(start - h, stop - h), 0, x.size - 1)]


def neighbour_mean(x: np.ndarray) -> np.ndarray:
    """Mean of the ``WINDOW - 1`` samples around each sample, itself left out (ends: repeated).

    From the running sum ``S`` of the padded samples (``S[k + 1] = S[k] + padded[k]``, in order),
    ``(S[i + WINDOW] - S[i] - x[i]) / (WINDOW - 1)``; the sum runs a chunk at a time, carried from one
    to the next, so it holds the very numbers of one ``np.cumsum`` without an array of its length."""
    mean = np.empty(x.size)
    carried = 0.0  # S at the chunk's first sample
    for start in range(0, x.size, _CHUNK):
        size = min(_CHUNK, x.size - start)
        sums = np.empty(size + WINDOW)
        sums[0] = carried
        sums[1:] = _padded(x, start, start + size + WINDOW - 1)
        sums[1] += carried
        np.cumsum(sums[1:], out=sums[1:])
        part = mean[start : start + size]
        np.subtract(sums[WINDOW:], sums[:size], out=part)
        part -= x[start : start + size]
        part /= WINDOW - 1
        carried = float(sums[size])
    return mean


def _over_threshold(absolute: np.ndarray, off: np.ndarray, quantum: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows whose residual's size ``absolute`` exceeds ``K_SIGMA`` robust sigmas plus a quantum, and
    those limits, where the linear residual's size ``off`` does too (module docstring).

    The sigma is the largest of the recording's, the neighbourhood's and the quantum; as the
    neighbourhood's only raises it, it is computed only where the others are exceeded (few rows).
    """
    floor = max(_MAD_TO_SIGMA * median(absolute), quantum)
    rows = np.flatnonzero(absolute > K_SIGMA * floor + quantum)
    around = np.clip(rows[:, None] + np.arange(-(WINDOW // 2), WINDOW // 2 + 1), 0, absolute.size - 1)
    local = _MAD_TO_SIGMA * np.median(absolute[around], axis=1)
    limit = K_SIGMA * np.maximum(local, floor) + quantum
    linear_limit = K_SIGMA * max(_MAD_TO_SIGMA * median(off), quantum) + quantum
    keep = (absolute[rows] > limit) & (off[rows] > linear_limit)
    return rows[keep], limit[keep]


def find_spikes(data: np.ndarray) -> Spikes:
    """Spikes in rates ``data`` (N,) or (N, n), deg/s, sampled evenly (rows without NaN).

    Returns
    -------
    Spikes
        Empty when nothing exceeds the threshold, or with fewer than :data:`WINDOW` samples.
    """
    x = np.asarray(data, dtype=np.float64)
    x = x.reshape(len(x), -1)
    rows, gyros, deviations, thresholds = [], [], [], []
    if len(x) >= WINDOW:
        for g in range(x.shape[1]):
            column = x[:, g]
            step = quantum(column)
            # each residual is computed into its own work array and taken to its size in place: the
            # same numbers as column - neighbour_median(column), etc., with two long arrays at a time
            residual = neighbour_median(column)
            np.subtract(column, residual, out=residual)
            negative = np.signbit(residual)
            absolute = np.abs(residual, out=residual)
            off = neighbour_mean(column)
            np.subtract(column, off, out=off)
            hit, limit = _over_threshold(absolute, np.abs(off, out=off), step)
            del off
            rows.append(hit)
            gyros.append(np.full(hit.size, g))
            deviations.append(np.where(negative[hit], -absolute[hit], absolute[hit]))
            thresholds.append(limit)
    if not rows:
        empty = np.zeros(0)
        return Spikes(empty.astype(np.int64), empty.astype(np.int64), empty, empty)
    order = np.argsort(np.concatenate(rows), kind="stable")
    return Spikes(
        np.concatenate(rows)[order].astype(np.int64),
        np.concatenate(gyros)[order].astype(np.int64),
        np.concatenate(deviations)[order],
        np.concatenate(thresholds)[order],
    )
