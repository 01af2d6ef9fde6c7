"""One sensor recorded twice: gyro columns that are the same sensor, found before a fusion.

A fusion weighs gyros by their independent noise; two copies of one sensor (a bag's IMU under two
topics, a phone's raw and bias-compensated streams) have none apart, and a filter fed both reports
the difference of two copies as a rate, or fails. Two columns are taken as one sensor when, on the
samples at rest (:mod:`vgyro_gui.core.motion`'s stretches left out: distinct IMUs of one board turn
together and correlate at 0.98-0.99 while it turns, not at rest), either

- their high-frequency parts are near-identical: the sample-to-sample differences correlate at
  :data:`SAME_DIFFERENCES` or more. Differences of two distinct sensors are their own white noise and
  quantization, independent; a common part (vibration, supply ripple) correlating them at 0.95 would
  have 19 times the variance of each sensor's own noise (rho = c / (c + e)), too little independent
  noise to fuse; or
- most of their samples are equal: where either column changes from its previous sample, both hold
  the same value in at least :data:`SAME_VALUES` of the rows. Only changes count, so two quantized
  sensors mostly at one level are not taken for copies; even so, each excursion of one sensor from a
  level the other holds ends in a match, so distinct sensors of coarse quantization reach up to half
  (measured: 0.50 for independent noise of 0.2 quanta, 0.26 at 1 quantum); a copy matches every
  change (a phone's raw and compensated axis: 99.6 %).

Both figures are measured on the consecutive rows at rest where every column is present (the
values: at the second row of each such pair). :func:`check_distinct` raises one ``DataError``
naming every pair.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vgyro_gui.errors import DataError

#: correlation of the sample-to-sample differences at rest from which two columns are one sensor
SAME_DIFFERENCES = 0.95
#: fraction of equal values (where either changes) from which two columns are one sensor
SAME_VALUES = 0.9
#: fewest rows a pair is judged on (fewer: not judged)
MIN_ROWS = 20
#: pairs named in the message at most (a board's 276 pairs would fill a screen)
NOTE_PAIRS = 4


@dataclass(frozen=True)
class SameSensor:
    """Two columns ``first`` < ``second`` that look like one sensor: ``diff_correlation`` of their
    sample-to-sample differences at rest, ``equal_fraction`` of equal values where either changes."""

    first: int
    second: int
    diff_correlation: float
    equal_fraction: float


#: consecutive rows judged at a time (their work arrays: 0.5 MB a column), so that an overnight record
#: needs no copy of its differences
_ROWS = 1 << 16


@dataclass
class _PairSums:
    """What every pair's two figures are made of, accumulated over the blocks of rows: the rows, the
    differences' means and centred co-moment matrix (merged block by block as Chan, Golub and LeVeque's
    pairwise update: as ``np.corrcoef`` of the whole to rounding), and per pair the rows where either
    column changes and those of them with equal values."""

    rows: int
    mean: np.ndarray  # (n,)
    comoment: np.ndarray  # (n, n): sum of (d - mean)(d - mean)^T
    moved: np.ndarray  # (n, n) int
    equal: np.ndarray  # (n, n) int

    @classmethod
    def of(cls, x: np.ndarray, follows: np.ndarray) -> _PairSums:
        """The sums of the columns of ``x`` over the differences between consecutive rows both kept
        (``follows``) and the values each difference ends at, one block of :data:`_ROWS` at a time."""
        n = x.shape[1]
        sums = cls(0, np.zeros(n), np.zeros((n, n)), np.zeros((n, n), np.int64), np.zeros((n, n), np.int64))
        for start in range(0, len(follows), _ROWS):
            kept = follows[start : start + _ROWS]
            stop = start + len(kept)
            # each column's rows contiguous (the pairs' comparisons read columns); no copy to pick rows
            # where all are kept (a record at rest without gaps)
            ends, begins = x[start + 1 : stop + 1].T, x[start:stop].T
            if not kept.all():
                ends, begins = ends[:, kept], begins[:, kept]
            values = np.ascontiguousarray(ends)
            sums.add(values - begins, values)
        return sums

    def add(self, differences: np.ndarray, values: np.ndarray) -> None:
        """Merge a block's ``differences`` and the ``values`` (n, k: a column a row) they end at."""
        k = differences.shape[1]
        if k == 0:
            return
        mean = differences.mean(axis=1)
        centred = differences - mean[:, None]
        shift, total = mean - self.mean, self.rows + k
        self.comoment += centred @ centred.T + np.outer(shift, shift) * (self.rows * k / total)
        self.mean += shift * (k / total)
        self.rows = total
        changed = differences != 0
        n = differences.shape[0]
        for i in range(n):
            for j in range(i + 1, n):
                changes = changed[i] | changed[j]
                self.moved[i, j] += int(np.count_nonzero(changes))
                self.equal[i, j] += int(np.count_nonzero(changes & (values[i] == values[j])))

    def figures(self, i: int, j: int) -> tuple[float, float]:
        """(difference correlation, equal fraction) of columns ``i`` < ``j``; NaN where fewer than
        :data:`MIN_ROWS` rows (or changes) judge it."""
        rho = np.nan
        c = self.comoment
        if self.rows >= MIN_ROWS and c[i, i] > 0 and c[j, j] > 0:
            rho = float(np.clip(c[i, j] / np.sqrt(c[i, i] * c[j, j]), -1.0, 1.0))
        moved = int(self.moved[i, j])
        return rho, (int(self.equal[i, j]) / moved if moved >= MIN_ROWS else np.nan)


def same_sensor_pairs(data: np.ndarray, at_rest: np.ndarray | None = None) -> list[SameSensor]:
    """The pairs of columns of ``data`` (N, n), deg/s, that look like one sensor on the rows
    ``at_rest`` (boolean (N,); None: all rows) where every column is present. See the module
    docstring. One pass over the record for every pair, each block's columns contiguous (8 h x 3 gyros at 100
    Hz: 0.14 s of CPU; 0.40 s with the rows picked in every block and the columns strided, 1.0 s for a
    pass per pair; 28 pairs of an 8-gyro board, 276 of a 24-gyro one, cost little more)."""
    x = np.asarray(data, dtype=np.float64)
    kept = np.asarray(np.isfinite(x).all(axis=1))
    if at_rest is not None:
        kept &= np.asarray(at_rest, dtype=bool)
    follows = kept[1:] & kept[:-1]  # differences between consecutive rows both kept
    if np.count_nonzero(follows) < MIN_ROWS:
        return []
    sums = _PairSums.of(x, follows)
    found = []
    for i in range(x.shape[1]):
        for j in range(i + 1, x.shape[1]):
            rho, equal = sums.figures(i, j)
            if rho >= SAME_DIFFERENCES or equal >= SAME_VALUES:
                found.append(SameSensor(i, j, rho, equal))
    return found


def same_sensor_message(pairs: Sequence[SameSensor], names: Sequence[str]) -> str:
    """'a and b look like the same sensor recorded twice (...): ...' naming every pair, with its
    figures at rest."""

    def figures(p: SameSensor) -> str:
        return f"{p.diff_correlation:+.4f}, {p.equal_fraction:.1%}"

    if len(pairs) == 1:
        p = pairs[0]
        named = f"{names[p.first]} and {names[p.second]}"
        why = (
            f"at rest, their sample-to-sample differences correlate at {p.diff_correlation:+.4f} and "
            f"{p.equal_fraction:.1%} of the changing samples are equal"
        )
    else:
        shown = pairs[:NOTE_PAIRS]
        named = ", ".join(f"{names[p.first]} and {names[p.second]} ({figures(p)})" for p in shown)
        if len(pairs) > NOTE_PAIRS:
            gyros = len({g for p in pairs for g in (p.first, p.second)})
            named += f" and {len(pairs) - NOTE_PAIRS} more pairs ({gyros} gyros in all)"
        why = (
            "in brackets, at rest: the correlation of the sample-to-sample differences, "
            "the equal changing samples"
        )
    return (
        f"{named} look like the same sensor recorded twice ({why}): the filters cannot weigh them "
        "apart; fuse distinct gyros (--gyro-columns, or one ROS topic with --topic)"
    )


def check_distinct(data: np.ndarray, names: Sequence[str], at_rest: np.ndarray | None = None) -> None:
    """Raise a ``DataError`` naming every pair of :func:`same_sensor_pairs`; nothing when there is none."""
    pairs = same_sensor_pairs(data, at_rest)
    if pairs:
        raise DataError(same_sensor_message(pairs, names))
