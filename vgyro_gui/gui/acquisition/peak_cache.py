"""The live plots' peak-decimated bins, kept from one redraw to the next.

:func:`~vgyro_gui.gui.acquisition.curve_bundle.peak_decimate` bins fixed in time, so a bin all of
whose frames have arrived never changes. :class:`PeakCache` keeps the complete bins of the last
redraw and reduces only the frames after them: a redraw that follows the live data reduces a bin
or two instead of the whole view (1.6 of the 8 ms of a 24-gyro redraw before).

A kept bin is reused only while the history still holds every one of its frames (frames are
known by their serial number, :attr:`~vgyro_gui.acquisition.live_session.LiveHistory.appended`,
so a cleared or trimmed history has its bins reduced again), for the same bin length and gyros.
The first bin drawn, one bin beyond the left edge of the view, then holds all of its frames where
a reduction of the frames from the left edge on would give only its latest ones.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vgyro_gui.gui.acquisition.curve_bundle import interleaved, peak_bins, too_few_to_reduce


class PeakCache:
    """The complete bins of the last :meth:`decimate`, for the next one."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        """Forget every bin kept."""
        self._key: tuple[float, tuple[int, ...]] | None = None
        self._bins = np.empty(0, np.int64)  # bin numbers j, increasing
        self._first = np.empty(0, np.int64)  # serial number of each bin's first frame
        self._low = self._high = np.empty((0, 0))
        self._done = 0  # serial number of the first frame after the kept bins

    def decimate(
        self,
        t: np.ndarray,
        rates: np.ndarray,
        columns: Sequence[int],
        bin_s: float,
        lo: int,
        hi: int,
        first: int,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``peak_decimate(t[a:hi], rates[a:hi][:, columns], bin_s)``, ``a`` the first frame held of
        the bin of frame ``lo``, from the bins kept where they still hold; ``first`` is the serial
        number of the frame ``t[0]``. Fewer than two frames a bin: ``t[lo:hi]`` and its rates."""
        if too_few_to_reduce(t[lo:hi], bin_s):
            self.clear()
            return t[lo:hi], rates[lo:hi][:, columns]
        key = (float(bin_s), tuple(columns))
        if key != self._key:
            self.clear()
            self._key = key
        start_bin = int(np.floor(t[lo] / bin_s))
        lo = _bin_start(t, lo, start_bin, bin_s)
        keep = int(np.searchsorted(self._bins, start_bin))
        reuse = (
            keep < len(self._bins)
            and self._bins[keep] == start_bin
            and self._first[keep] == first + lo  # that bin's frames are all still held
            and self._done - first < hi
        )
        start = self._done - first if reuse else lo
        bins, edges, low, high = peak_bins(t[start:hi], rates[start:hi][:, columns], bin_s)
        if reuse and bins[0] <= self._bins[-1]:  # time went back: reduce the whole view again
            reuse, start = False, lo
            bins, edges, low, high = peak_bins(t[start:hi], rates[start:hi][:, columns], bin_s)
        kept = slice(keep, len(self._bins)) if reuse else slice(0, 0)
        k = len(columns)
        all_bins = np.concatenate([self._bins[kept], bins])
        all_low = np.concatenate([self._low[kept].reshape(-1, k), low])
        all_high = np.concatenate([self._high[kept].reshape(-1, k), high])
        # keep all but the newest bin: more of its frames may still come
        complete = len(all_bins) - 1
        self._bins, self._low, self._high = all_bins[:complete], all_low[:complete], all_high[:complete]
        self._first = np.concatenate([self._first[kept], first + start + edges])[:complete]
        self._done = first + start + int(edges[-1])
        return interleaved(all_bins, all_low, all_high, bin_s)


def _bin_start(t: np.ndarray, i: int, j: int, bin_s: float) -> int:
    """The index of the first frame in ``t`` (s, increasing) of bin ``j``, the bin of frame ``i``."""
    k = int(np.searchsorted(t[: i + 1], j * bin_s, "left"))
    while k < i and np.floor(t[k] / bin_s) < j:  # the product rounded the other way
        k += 1
    while k > 0 and np.floor(t[k - 1] / bin_s) >= j:
        k -= 1
    return k
