"""A spike of one sample among 24 gyros at 1 kHz still shows on the live plots: the bins of two pixels
hold ~130 frames each, and their min and max are drawn (peak decimation), never a subsample, also
after the view has scrolled on (the bins kept from redraw to redraw, the curves' image shifted)."""

from __future__ import annotations

import numpy as np
from live_plots_helpers import shown_plots
from PySide6.QtCore import QPointF
from PySide6.QtGui import QColor

from vgyro_gui.gui.widgets.palette import gyro_colour

GYROS = 24
RATE_HZ = 1000.0
SPIKE_GYRO, SPIKE_T, SPIKE_DEG_S = 13, 50.0, 40.0  # one sample; the noise is 0.3 deg/s


def test_a_one_sample_spike_is_drawn_whole_after_scrolling(qtbot):
    plots, ring, history = shown_plots(qtbot, GYROS, 700, 100_000)
    plots.set_window(60.0)
    plots.set_history(history, 1.0 / RATE_HZ)
    noise = np.random.default_rng(5).normal(scale=0.3, size=(80_000, GYROS))
    spike_row = int(SPIKE_T * RATE_HZ)
    noise[spike_row, SPIKE_GYRO] = SPIKE_DEG_S
    index = np.arange(len(noise))
    for stop in range(61_000, 80_001, 200):  # 61 s, then a redraw every 0.2 s of frames: it scrolls
        start = ring.total_written
        ring.write(
            index[start:stop] / RATE_HZ, index[start:stop] / RATE_HZ, index[start:stop], noise[start:stop]
        )
        history.pull(ring)
        plots.redraw()
        qtbot.wait(1)
    x0, x1 = plots.visible_range()
    assert x0 < SPIKE_T - 20 and x1 > 79.9  # the view follows the newest 60 s, the spike well inside
    bin_s = 2 * 60.0 / plots.plots[0].getViewBox().width()
    assert bin_s * RATE_HZ > 100  # a bin holds over a hundred frames
    # the plot of the spike's gyro (the overlaid plots hold 6 gyros each), and its curve there
    bundle = [b for b in plots.bundles if plots.curves.index(b.curves[0]) <= SPIKE_GYRO][-1]
    k = SPIKE_GYRO - plots.curves.index(bundle.curves[0])
    x, y = bundle.curves[k].getOriginalDataset()
    assert y.max() == SPIKE_DEG_S and x[np.argmax(y)] <= SPIKE_T < x[np.argmax(y)] + bin_s
    assert bundle.image.full_paints < 20  # it was scrolled, not painted again at every redraw
    # on screen: the gyro's colour up to the spike's height, in the spike's column, and nowhere else
    # above the noise
    box = bundle.getViewBox()
    image = plots.grab().toImage()
    top = plots.mapFromScene(box.mapViewToScene(QPointF(SPIKE_T, 0.9 * SPIKE_DEG_S)))
    low = plots.mapFromScene(box.mapViewToScene(QPointF(SPIKE_T, 0.2 * SPIKE_DEG_S)))
    colour = QColor(gyro_colour(SPIKE_GYRO)).rgb() & 0xFFFFFF
    hits = {
        px
        for py in range(top.y(), low.y())
        for px in range(image.width())
        if image.pixel(px, py) & 0xFFFFFF == colour
    }
    assert hits and max(hits) - min(hits) <= 2 and abs(min(hits) - top.x()) <= 3
