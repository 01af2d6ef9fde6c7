"""The live plots' decimated bins kept from redraw to redraw: always what a fresh reduction gives."""

from __future__ import annotations

import numpy as np

from vgyro_gui.acquisition.live_session import LiveHistory
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.gui.acquisition import peak_cache
from vgyro_gui.gui.acquisition.curve_bundle import peak_decimate
from vgyro_gui.gui.acquisition.peak_cache import PeakCache

RATE_HZ = 100.0
BIN_S = 0.146  # 14.6 frames a bin: bins of 14 and 15 frames
COLUMNS = [3, 0, 2]


def fresh(history: LiveHistory, lo: int, hi: int, bin_s: float = BIN_S) -> tuple[np.ndarray, np.ndarray]:
    """The reduction from scratch of the frames lo..hi - 1, the first bin taken whole."""
    t = history.t
    first_bin = np.floor(t[lo] / bin_s)
    while lo > 0 and np.floor(t[lo - 1] / bin_s) == first_bin:
        lo -= 1
    return peak_decimate(t[lo:hi], history.rates[lo:hi][:, COLUMNS], bin_s)


def view(history: LiveHistory, span_s: float) -> tuple[int, int]:
    """The frames of the last ``span_s`` seconds, as the live plots take them."""
    t = history.t
    return max(0, int(np.searchsorted(t, t[-1] - span_s)) - 1), len(t)


def feed(ring: RingBuffer, rng: np.random.Generator, start: int, count: int) -> int:
    index = np.arange(start, start + count)
    ring.write(index / RATE_HZ, index / RATE_HZ, index, rng.normal(size=(count, 4)))
    return start + count


def decimate(cache: PeakCache, history: LiveHistory, lo: int, hi: int, bin_s: float = BIN_S):
    first = history.appended - len(history)
    return cache.decimate(history.t, history.rates, COLUMNS, bin_s, lo, hi, first)


def test_following_the_stream_gives_what_a_fresh_reduction_gives_while_reducing_only_the_new_bins(
    monkeypatch,
):
    rng = np.random.default_rng(5)
    ring, history, cache = RingBuffer(3_000, 4), LiveHistory(3_000, 4), PeakCache()
    sent = 0
    for block in [400, 1, 3, 17, 0, 15, 250, 2, 29, 600, 1_000, 1_700, 5]:  # the history wraps too
        sent = feed(ring, rng, sent, block)
        history.pull(ring)
        lo, hi = view(history, 10.0)
        x, y = decimate(cache, history, lo, hi)
        expected_x, expected_y = fresh(history, lo, hi)
        np.testing.assert_array_equal(x, expected_x)
        np.testing.assert_array_equal(y, expected_y)
    # the next redraw reduces only the frames of the newest bins, not the whole view
    reduced = []
    real = peak_cache.peak_bins
    monkeypatch.setattr(peak_cache, "peak_bins", lambda t, *rest: reduced.append(len(t)) or real(t, *rest))
    sent = feed(ring, rng, sent, 3)
    history.pull(ring)
    lo, hi = view(history, 10.0)
    np.testing.assert_array_equal(decimate(cache, history, lo, hi)[1], fresh(history, lo, hi)[1])
    assert len(reduced) == 1 and reduced[0] <= 2 * BIN_S * RATE_HZ < (hi - lo) / 10


def test_bins_losing_frames_to_a_full_history_are_reduced_again():
    rng = np.random.default_rng(7)
    ring, history, cache = RingBuffer(600, 4), LiveHistory(600, 4), PeakCache()
    sent = 0
    for block in [700, 5, 9, 14, 3, 30, 1]:  # a view longer than the 6 s held: its head is trimmed
        sent = feed(ring, rng, sent, block)
        history.pull(ring)
        lo, hi = view(history, 20.0)
        np.testing.assert_array_equal(decimate(cache, history, lo, hi)[1], fresh(history, lo, hi)[1])


def test_a_cleared_history_a_new_bin_length_and_other_columns_are_reduced_again():
    rng = np.random.default_rng(6)
    ring, history, cache = RingBuffer(5_000, 4), LiveHistory(5_000, 4), PeakCache()
    sent = feed(ring, rng, 0, 2_000)
    history.pull(ring)
    decimate(cache, history, *view(history, 15.0))
    # cleared: the frames come again from the next one on, the old bins must not come back
    history.clear()
    sent = feed(ring, rng, sent, 40)
    history.pull(ring)
    lo, hi = view(history, 15.0)
    np.testing.assert_array_equal(decimate(cache, history, lo, hi)[1], fresh(history, lo, hi)[1])
    sent = feed(ring, rng, sent, 500)
    history.pull(ring)
    for bin_s in (BIN_S, 0.3, 0.05):  # a zoom: another bin length
        lo, hi = view(history, 4.0)
        np.testing.assert_array_equal(
            decimate(cache, history, lo, hi, bin_s)[1], fresh(history, lo, hi, bin_s)[1]
        )
    # other gyros drawn: their own bins
    lo, hi = view(history, 4.0)
    first = history.appended - len(history)
    _, y = cache.decimate(history.t, history.rates, [1], BIN_S, lo, hi, first)
    expected = fresh(history, lo, hi)[1]  # COLUMNS again: 3, 0, 2, from scratch
    _, again = cache.decimate(history.t, history.rates, COLUMNS, BIN_S, lo, hi, first)
    np.testing.assert_array_equal(again, expected)
    assert not np.array_equal(y[:, 0], expected[:, 1])  # gyro 1 is not gyro 0
    # panned back in time at the same bin length: the kept bins lie after the view
    lo, hi = 10, 300
    np.testing.assert_array_equal(decimate(cache, history, lo, hi)[1], fresh(history, lo, hi)[1])
    # fewer than two frames a bin: the frames as they are
    x, y = decimate(cache, history, 500, 520, bin_s=0.5 / RATE_HZ)
    np.testing.assert_array_equal(x, history.t[500:520])
    np.testing.assert_array_equal(y, history.rates[500:520][:, COLUMNS])
