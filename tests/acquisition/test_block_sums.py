"""The live history's mean and 1-sigma of a window from block sums (``acquisition.block_sums``): the
same as numpy's over the frames held, whatever the window, across the history's moves and clears."""

from __future__ import annotations

import numpy as np

from vgyro_gui.acquisition.block_sums import BLOCK
from vgyro_gui.acquisition.live_session import LiveHistory
from vgyro_gui.acquisition.ring_buffer import RingBuffer


def test_window_statistics_equal_numpys_across_moves_and_clears():
    rng = np.random.default_rng(5)
    capacity, gyros = 5 * BLOCK + 17, 4
    ring = RingBuffer(capacity, gyros)
    history = LiveHistory(capacity, gyros)
    # a bias of 1000 deg/s over a 1-sigma of 0.001: the squares' sums would lose every digit of the
    # variance without the reference taken off them
    bias, sigma = np.array([1000.0, -3.0, 0.0, 0.5]), np.array([1e-3, 0.2, 1.0, 0.05])
    written = 0
    for step in range(60):
        count = int(rng.integers(1, 3 * BLOCK))
        index = np.arange(written, written + count)
        ring.write(index / 1000.0, index / 1000.0, index, rng.normal(bias, sigma, (count, gyros)))
        written += count
        history.pull(ring)  # moves its frames to the front every ``capacity`` or so
        if step == 30:
            history.clear()
            continue
        for _ in range(5):
            a, b = sorted(int(v) for v in rng.integers(0, len(history) + 1, 2))
            n, mean, one_sigma = history.stats(slice(a, b))
            held = history.rates[a:b]
            assert n == b - a
            if n < 2:
                assert np.all(np.isnan(mean)) and np.all(np.isnan(one_sigma))
                continue
            np.testing.assert_allclose(mean, held.mean(axis=0), rtol=1e-12, atol=1e-10)
            np.testing.assert_allclose(one_sigma, held.std(axis=0, ddof=1), rtol=1e-7)
