"""The live plots as drawn: every overlaid gyro on screen in its colour, the stacked plots' time grid
from the bottom axis, the legend's click-to-hide, and one paint per redraw."""

from __future__ import annotations

import numpy as np
import pytest
from live_plots_helpers import shown_plots
from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QColor

from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.gui.acquisition.live_plots import LivePlots
from vgyro_gui.gui.widgets.palette import gyro_colour

GYROS = 10  # overlaid: 3, 3, 2, 2 gyros in four plots


def stream(ring: RingBuffer, start: int, count: int) -> None:
    """Gyro ``i``: noise of 0.1 deg/s around ``i`` deg/s (apart from the others), 100 Hz."""
    index = np.arange(start, start + count)
    noise = np.random.default_rng(start).normal(scale=0.1, size=(count, GYROS))
    ring.write(index / 100.0, index / 100.0, index, noise + np.arange(GYROS))


@pytest.fixture
def plots(qtbot):
    plots, ring, history = shown_plots(qtbot, GYROS, 700, 10_000)
    stream(ring, 0, 3000)
    history.pull(ring)
    plots.set_history(history)
    plots.ring, plots.history = ring, history
    return plots


def colours_on_screen(plots: LivePlots) -> set[str]:
    image = plots.grab().toImage()
    step = 2
    return {
        QColor(image.pixel(x, y)).name().upper()
        for x in range(0, image.width(), step)
        for y in range(0, image.height(), step)
    }


def test_every_overlaid_gyro_is_drawn_in_its_colour_and_the_legend_hides_one(qtbot, plots):
    assert plots.overlaid and [len(b.curves) for b in plots.bundles] == [3, 3, 2, 2]
    plots.refresh()
    x0, x1 = plots.visible_range()
    bin_s = 2 * 10.0 / plots.plots[0].getViewBox().width()  # two pixels: overlaid
    assert x1 - x0 == pytest.approx(10.0) and 29.99 < x1 <= 29.99 + bin_s + 1e-9
    assert set(map(str.upper, (gyro_colour(i) for i in range(GYROS)))) <= colours_on_screen(plots)
    # the newest 10 s (1000 frames), decimated: two points per bin of two pixels (a bin or two either side)
    x, y = plots.curves[4].getOriginalDataset()
    width = plots.plots[0].getViewBox().width()
    assert width - 4 <= len(x) <= width + 6 < 1000
    assert y.min() == pytest.approx(plots.history.rates[-1000:, 4].min(), abs=0.3)
    # a click on a legend entry hides that gyro, a second one shows it again
    legend = plots.legends[0]
    assert legend.curves[1] is plots.curves[1] and legend.names == ["gyro1", "gyro2", "gyro3"]
    where = plots.mapFromScene(legend.mapToScene(legend.entry_rect(1).center()))
    qtbot.mouseClick(plots.viewport(), Qt.MouseButton.LeftButton, pos=where)
    assert not plots.curves[1].isVisible() and plots.curves[0].isVisible()
    assert gyro_colour(1).upper() not in colours_on_screen(plots)
    qtbot.mouseClick(plots.viewport(), Qt.MouseButton.LeftButton, pos=where)
    assert plots.curves[1].isVisible() and gyro_colour(1).upper() in colours_on_screen(plots)


def test_the_stacked_plots_share_the_bottom_time_axis_and_its_grid(plots):
    plots.refresh()
    assert [p.getAxis("bottom").isVisible() for p in plots.plots] == [False, False, False, True]
    axis = plots.plots[-1].getAxis("bottom")
    x0, x1 = plots.visible_range()
    ticks = axis.tickValues(x0, x1, plots.plots[-1].getViewBox().width())  # pyqtgraph's own
    for bundle in plots.bundles[:-1]:
        drawn = [[line.x1() for line in lines] for _, lines in bundle._grid]
        assert len(drawn) == len(ticks)  # the same time grid in every plot
        for lines, (_, values) in zip(drawn, ticks):
            assert lines == pytest.approx(values, abs=1e-9 * (x1 - x0))


def test_short_overlaid_plots_label_their_axis_with_the_unit_alone(plots):
    # four plots of a few gyros each: "rate (deg/s)" was taller than a plot and ran into the next
    labels = [p.getAxis("left").labelString() for p in plots.plots]
    assert all("deg/s" in text and "rate" not in text for text in labels)


class PaintCounter(QObject):
    def __init__(self) -> None:
        super().__init__()
        self.paints = 0

    def eventFilter(self, obj, event):  # noqa: N802 (Qt's name)
        if event.type() == QEvent.Type.Paint:
            self.paints += 1
        return False


def test_a_redraw_paints_the_plots_once(qtbot, plots):
    plots.refresh()
    qtbot.wait(100)
    counter = PaintCounter()
    plots.viewport().installEventFilter(counter)
    start = plots.draws
    for k in range(5):
        stream(plots.ring, 3000 + 100 * k, 100)
        plots.history.pull(plots.ring)
        plots.redraw()
        qtbot.wait(60)
    plots.viewport().removeEventFilter(counter)
    assert plots.draws - start == 5
    assert counter.paints == 5  # pyqtgraph's deferred range change would paint each redraw twice
