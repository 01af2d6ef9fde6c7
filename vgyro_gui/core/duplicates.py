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


def _pair_blocks(x: np.ndarray, follows: np.ndarray, i: int, j: int):
    """``(da, db, a, b)`` of columns ``i`` and ``j`` of ``x`` a block of rows at a time: the differences
    between consecutive rows both kept (``follows``) and the values each difference ends at."""
    for start in range(0, len(follows), _ROWS):
        kept = follows[start : start + _ROWS]
        stop = start + len(kept)
        a, b = x[start + 1 : stop + 1, i][kept], x[start + 1 : stop + 1, j][kept]
        yield a - x[start:stop, i][kept], b - x[start:stop, j][kept], a, b


def _pair(x: np.ndarray, follows: np.ndarray, i: int, j: int) -> tuple[float, float]:
    """(difference correlation, equal fraction) of columns ``i`` and ``j`` over the ``follows`` rows:
    Pearson's correlation in two passes over the blocks (the means, then the centred sums: as
    ``np.corrcoef`` to rounding), and the equal values where either column changes."""
    rows, sums, moved, equal = 0, np.zeros(2), 0, 0
    for da, db, a, b in _pair_blocks(x, follows, i, j):
        rows += da.size
        sums += (np.add.reduce(da), np.add.reduce(db))
        changes = (da != 0) | (db != 0)
        moved += int(np.count_nonzero(changes))
        equal += int(np.count_nonzero(a[changes] == b[changes]))
    rho = np.nan
    if rows >= MIN_ROWS:
        mean_a, mean_b = sums / rows
        products = np.zeros(3)  # sum of a'a', b'b', a'b'
        for da, db, _, _ in _pair_blocks(x, follows, i, j):
            da, db = da - mean_a, db - mean_b
            products += (np.dot(da, da), np.dot(db, db), np.dot(da, db))
        if products[0] > 0 and products[1] > 0:
            rho = float(np.clip(products[2] / np.sqrt(products[0] * products[1]), -1.0, 1.0))
    return rho, (equal / moved if moved >= MIN_ROWS else np.nan)


def same_sensor_pairs(data: np.ndarray, at_rest: np.ndarray | None = None) -> list[SameSensor]:
    """The pairs of columns of ``data`` (N, n), deg/s, that look like one sensor on the rows
    ``at_rest`` (boolean (N,); None: all rows) where every column is present. See the module
    docstring."""
    x = np.asarray(data, dtype=np.float64)
    kept = np.asarray(np.isfinite(x).all(axis=1))
    if at_rest is not None:
        kept &= np.asarray(at_rest, dtype=bool)
    follows = kept[1:] & kept[:-1]  # differences between consecutive rows both kept
    if np.count_nonzero(follows) < MIN_ROWS:
        return []
    found = []
    for i in range(x.shape[1]):
        for j in range(i + 1, x.shape[1]):
            rho, equal = _pair(x, follows, i, j)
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
        named = ", ".join(f"{names[p.first]} and {names[p.second]} ({figures(p)})" for p in pairs)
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
