"""The gap-free stretches of a series, laid out so that a least-squares fit handles all of them in a few
numpy calls instead of a Python loop per stretch (a VG1 output with 1 % of its rows missing has over a
thousand).

The stretches are grouped by length, each group one zero-padded 2-D array (a stretch per row, zeros
after its end). A group holds the stretches whose lengths have the same number of binary digits, so
its rows are less than twice as long as its shortest stretch: the padding costs at most as much again
as the samples, and there are at most ~20 groups (one for a series without gaps, without padding).
Row-wise operations (a lagged product, ``scipy.signal.lfilter(..., axis=1)``) then never mix two
stretches: what lies after a stretch's end is zero, and :meth:`Stretches.inside` leaves it out.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Stretches:
    """Gap-free stretches, demeaned, grouped by length.

    Attributes
    ----------
    rows : tuple of (S_g, L_g) ndarray
        Each group's stretches, one a row from its first column, zero after its end (L_g: the group's
        longest stretch).
    lengths : tuple of (S_g,) int ndarray
        Samples of each row's stretch.
    mean : float
        The mean removed (of every sample kept, in the series' units).
    """

    rows: tuple[np.ndarray, ...]
    lengths: tuple[np.ndarray, ...]
    mean: float

    @classmethod
    def of(cls, series: np.ndarray, shortest: int) -> Stretches:
        """The stretches of ``series`` (N,) between its NaN of at least ``shortest`` samples, demeaned."""
        finite = np.isfinite(series)
        edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
        starts, lengths = edges[::2], edges[1::2] - edges[::2]
        kept = lengths >= shortest
        starts, lengths = starts[kept], lengths[kept]
        if starts.size == 1:
            one = series[starts[0] : starts[0] + lengths[0]]
            mean = float(one.mean())
            return cls(((one - mean)[None],), (lengths,), mean)
        keep = np.zeros(series.size + 1, np.int8)
        np.add.at(keep, starts, 1)
        np.add.at(keep, starts + lengths, -1)
        mean = float(series[np.cumsum(keep[:-1]) > 0].mean()) if starts.size else 0.0
        digits = np.frexp(lengths.astype(float))[1]  # the bit length of each stretch's length
        rows, sizes = [], []
        for d in np.unique(digits):
            group = np.flatnonzero(digits == d)
            n = lengths[group]
            columns = np.arange(n.max())
            inside = columns < n[:, None]
            block = np.zeros(inside.shape)
            block[inside] = series[(starts[group][:, None] + columns)[inside]] - mean
            rows.append(block)
            sizes.append(n)
        return cls(tuple(rows), tuple(sizes), mean)

    @property
    def samples(self) -> int:
        """Samples in all the stretches."""
        return int(sum(int(n.sum()) for n in self.lengths))

    def groups(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Each group's rows (S_g, L_g) and lengths (S_g,)."""
        return zip(self.rows, self.lengths, strict=True)

    def inside(self, group: int, block: np.ndarray, first: int) -> np.ndarray:
        """The values (1-D, row by row) of ``block`` (S_g, L_g - first: columns ``first``.. of group
        ``group``'s rows, or an array aligned with them) that lie inside the stretches."""
        n = self.lengths[group]
        if np.all(n == first + block.shape[1]):  # no padding (a series without gaps): a view
            return block.ravel()
        return block[np.arange(first, first + block.shape[1]) < n[:, None]]

    def residual_count(self, skipped: int) -> int:
        """Samples of all the stretches after their first ``skipped`` each."""
        return int(sum(int(np.maximum(0, n - skipped).sum()) for n in self.lengths))
