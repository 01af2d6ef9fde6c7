"""The live plots break their curves at gaps: frames that never came are not bridged by a straight
line, whether the frames are drawn as they are (a short view) or peak-decimated (a long one)."""

from __future__ import annotations

import numpy as np
import pytest
from live_plots_helpers import shown_plots

from vgyro_gui.gui.acquisition.curve_bundle import gap_connections
from vgyro_gui.gui.acquisition.curve_image import curve_paths

RATE_HZ = 100.0


def stream_with_gap(ring, frames: int, gap: slice) -> None:
    """``frames`` frames at 100 Hz (t = seq / rate), those of ``gap`` never sent."""
    index = np.delete(np.arange(frames), np.arange(frames)[gap])
    rates = np.random.default_rng(1).normal(size=(len(index), ring.n_channels))
    ring.write(index / RATE_HZ, index / RATE_HZ, index, rates)


def breaks_of(plots) -> list[float]:
    """Times (s) of the points after which the first curve's line stops (its path's moves)."""
    bundle = plots.bundles[0]
    x, ys = bundle.data
    path = curve_paths(x, ys, bundle.connect)[0]
    moves = [path.elementAt(i).x for i in range(1, path.elementCount()) if path.elementAt(i).isMoveTo()]
    return moves


def test_gap_connections_mark_the_point_before_each_gap():
    x = np.array([0.0, 0.01, 0.02, 0.05, 0.06, 0.08])  # 3 frames missing, then 1
    np.testing.assert_array_equal(gap_connections(x, 0.01), [1, 1, 0, 1, 0, 1])
    assert gap_connections(np.arange(10) / 100.0, 0.01) is None  # no gap: the fast path
    assert gap_connections(np.array([0.0, 0.014]), 0.01) is None  # a late frame is no gap


@pytest.mark.parametrize("window_s", [5.0, 60.0])  # frames as they are, then decimated
def test_the_curve_stops_at_a_gap_and_starts_again_after_it(qtbot, window_s):
    plots, ring, history = shown_plots(qtbot, 2, 400, 20_000)
    plots.set_window(window_s)
    stream_with_gap(ring, int(min(window_s, 10.0) * RATE_HZ), slice(200, 300))  # 2 s to 3 s missing
    history.pull(ring)
    plots.set_history(history, 1.0 / RATE_HZ)
    plots.refresh()
    moves = breaks_of(plots)
    assert len(moves) == 1 and moves[0] == pytest.approx(3.0, abs=window_s / 400 * 3)
    # nothing drawn inside the gap: the last point before it is at 2 s (give or take a bin)
    x, _ = plots.bundles[0].data
    assert not np.any((x > 2.0 + window_s / 200) & (x < 3.0 - window_s / 200))
    qtbot.waitUntil(lambda: plots.bundles[0].image.full_paints >= 1, timeout=3000)  # painted with it


def test_without_gap_the_curve_is_one_line(qtbot):
    plots, ring, history = shown_plots(qtbot, 2, 400, 20_000)
    stream_with_gap(ring, 1000, slice(0, 0))
    history.pull(ring)
    plots.set_history(history, 1.0 / RATE_HZ)
    plots.refresh()
    assert plots.bundles[0].connect is None and breaks_of(plots) == []
