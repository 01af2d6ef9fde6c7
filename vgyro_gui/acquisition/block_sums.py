"""The mean and 1-sigma of any stretch of the live history, from sums kept a block at a time.

The Acquisition tab shows each gyro's mean and 1-sigma over the frames in view, every 0.4 s; at
1 kHz x 24 with the 60 s view that was ``mean`` and ``std`` over 60,000 x 24 samples on the GUI thread
(7 ms, 20 ms on a loaded machine). :class:`BlockSums` keeps, per block of :data:`BLOCK` frames of the
history's storage, the sum and the sum of squares of the rates less a reference (the first frame
summed: a gyro's bias then cancels from the squares, so the variance keeps its digits). A stretch's
figures are the complete blocks' sums plus the few frames at its two ends: O(n / BLOCK + BLOCK) rather
than O(n), and each frame enters a block's sums once, when a window first covers its block.
"""

from __future__ import annotations

import numpy as np

#: frames per block: a stretch's two ends add at most twice this many frames to its sums
BLOCK = 256


class BlockSums:
    """Block sums over a storage array of rates (N, n) whose rows below ``stop`` never change until
    :meth:`reset` (the history moved or dropped its frames)."""

    def __init__(self, n_channels: int) -> None:
        self._sums = np.zeros((0, 2, n_channels))  # per block: sum, sum of squares (less the reference)
        self._lo = self._hi = 0  # the blocks whose sums are stored
        self._ref = np.zeros(n_channels)

    def reset(self) -> None:
        """Forget the sums (the storage's rows moved)."""
        self._lo = self._hi = 0

    def stats(self, rates: np.ndarray, start: int, stop: int) -> tuple[int, np.ndarray, np.ndarray]:
        """(frames, mean, 1-sigma with ddof 1) per channel of ``rates[start:stop]``; NaN below 2 frames.

        ``rates`` is the whole storage: the sums of its complete blocks below ``stop`` are made once.
        """
        n = stop - start
        if n < 2:
            nan = np.full(rates.shape[1], np.nan)
            return n, nan, nan
        first, last = -(-start // BLOCK), stop // BLOCK  # the complete blocks within the stretch
        if first >= last:  # no complete block: the frames themselves, less the first
            ref = rates[start]
            s1, s2 = _sums(rates[start:stop] - ref)
        else:
            self._fill(rates, first, last)
            ref = self._ref
            s1, s2 = self._sums[first:last].sum(axis=0)
            for a, b in ((start, first * BLOCK), (last * BLOCK, stop)):
                e1, e2 = _sums(rates[a:b] - ref)
                s1, s2 = s1 + e1, s2 + e2
        mean = s1 / n
        variance = np.maximum(s2 - s1 * mean, 0.0) / (n - 1)
        return n, ref + mean, np.sqrt(variance)

    def _fill(self, rates: np.ndarray, first: int, last: int) -> None:
        """Sums of the storage's blocks ``first`` to ``last`` (those not stored yet: a view that
        follows the stream adds a block or two; one after a reset, or apart from the stored ones,
        starts afresh, its reference its first frame)."""
        if self._lo == self._hi or first > self._hi or last < self._lo:
            self._lo = self._hi = first
            self._ref = rates[first * BLOCK].copy()
        if len(self._sums) < last:
            grown = np.zeros((max(last, 2 * len(self._sums)), *self._sums.shape[1:]))
            grown[self._lo : self._hi] = self._sums[self._lo : self._hi]
            self._sums = grown
        for a, b in ((first, self._lo), (self._hi, last)):
            if a < b:
                d = (rates[a * BLOCK : b * BLOCK] - self._ref).reshape(-1, BLOCK, rates.shape[1])
                self._sums[a:b, 0] = d.sum(axis=1)
                self._sums[a:b, 1] = np.einsum("ijk,ijk->ik", d, d)
        self._lo, self._hi = min(self._lo, first), max(self._hi, last)


def _sums(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per column of ``d`` (k, n): the sum and the sum of squares."""
    return d.sum(axis=0), np.einsum("ij,ij->j", d, d)
