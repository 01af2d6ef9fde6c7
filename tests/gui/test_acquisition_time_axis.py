"""The live plots' time axis (gui.acquisition.time_axis): laid out once per strip of time, its labels
still pyqtgraph's own at every moment of a scroll, and on screen where they say."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import pytest
from live_plots_helpers import shown_plots
from PySide6.QtGui import QColor, QFont, QPainter, QPicture

from vgyro_gui.gui.acquisition.time_axis import TimeAxis

GYROS = 8  # overlaid: four plots of two, the bottom one with the time axis


def pyqtgraph_labels(axis: TimeAxis) -> list[tuple[tuple, str]]:
    """The labels pyqtgraph's own ``AxisItem`` would draw for the axis as it stands (rect, text), with
    as many levels labelled as the strip labels; the axis's state left as it was."""
    saved = axis.picture, axis.style["maxTextLevel"], axis.textHeight
    axis.style["maxTextLevel"] = axis.label_levels - 1
    picture = QPicture()
    painter = QPainter(picture)
    specs = pg.AxisItem.generateDrawSpecs(axis, painter)
    painter.end()
    axis.picture, axis.style["maxTextLevel"], axis.textHeight = saved
    return [(rect.getRect(), text) for rect, _, text in specs[2]]


def ours(axis: TimeAxis) -> list[tuple[tuple, str]]:
    return [(rect.getRect(), text) for rect, text in axis.label_specs()]


def same_labels(a: list[tuple[tuple, str]], b: list[tuple[tuple, str]]) -> bool:
    return [t for _, t in a] == [t for _, t in b] and np.allclose(
        [r for r, _ in a], [r for r, _ in b], atol=1e-6
    )


@pytest.fixture
def plots(qtbot):
    plots, ring, history = shown_plots(qtbot, GYROS, 600, 20_000)
    plots.ring, plots.history = ring, history
    plots.set_history(history, 0.01)
    return plots


def stream_to(plots, seconds: float) -> None:
    """Frames at 100 Hz up to ``seconds``, pulled into the history (noise around 0 deg/s)."""
    ring = plots.ring
    start = ring.total_written
    index = np.arange(start, int(seconds * 100))
    rates = np.random.default_rng(start).normal(scale=0.1, size=(len(index), GYROS))
    ring.write(index / 100.0, index / 100.0, index, rates)
    plots.history.pull(ring)


def test_labels_stay_pyqtgraphs_own_while_the_view_scrolls_and_the_layout_is_made_once_a_strip(plots):
    axis = plots.plots[-1].getAxis("bottom")
    assert isinstance(axis, TimeAxis)
    stream_to(plots, 12.0)  # past the first window: the view scrolls from here on
    plots.refresh()
    made = axis.strips_made
    seen = set()
    for step in range(1, 120):  # 5.95 s of scrolling by 0.05 s: ticks come in and go out at either edge
        stream_to(plots, 12.0 + 0.05 * step)
        plots.redraw()
        plots.viewport().repaint()
        x0, x1 = plots.visible_range()
        assert x1 == pytest.approx(12.0 + 0.05 * step, abs=0.05)
        labels = ours(axis)
        assert same_labels(labels, pyqtgraph_labels(axis)), (x0, x1)
        assert labels and all(x0 <= float(text) <= x1 for _, text in labels)
        seen.update(text for _, text in labels)
    # a 10 s view scrolled by 6 s stays in its strip (a view's width either side): one layout at most
    assert axis.strips_made - made <= 1
    times = sorted(float(text) for text in seen)
    assert times[0] <= 4.0 and times[-1] >= 16.0  # labels left at the left edge and came in at the right


def test_a_zoom_lays_the_axis_out_again_and_its_labels_are_still_right(plots):
    axis = plots.plots[-1].getAxis("bottom")
    stream_to(plots, 30.0)
    plots.refresh()
    for x0, x1 in ((10.0, 10.7), (0.0, 300.0), (12.25, 13.5), (-5000.0, 5000.0)):
        made = axis.strips_made
        plots.plots[0].setXRange(x0, x1, padding=0.0)
        plots.viewport().repaint()
        assert axis.strips_made == made + 1
        labels = ours(axis)
        assert len(labels) >= 2 and same_labels(labels, pyqtgraph_labels(axis)), (x0, x1)


def test_a_new_tick_font_is_measured_again(plots):
    axis = plots.plots[-1].getAxis("bottom")
    stream_to(plots, 12.0)
    plots.refresh()
    plots.viewport().repaint()
    before = ours(axis)
    font = QFont()
    font.setPointSize(font.pointSize() * 2)
    axis.setTickFont(font)
    plots.viewport().repaint()
    after = ours(axis)
    assert same_labels(after, pyqtgraph_labels(axis))
    assert min(r[2] for r, _ in after) > max(r[2] for r, _ in before)  # wider text: measured anew


def test_the_labels_are_painted_where_they_are_said_to_be(plots):
    axis = plots.plots[-1].getAxis("bottom")
    stream_to(plots, 14.0)
    plots.refresh()
    image = plots.grab().toImage()
    labels = axis.label_specs()
    assert len(labels) >= 3

    def dark(rect) -> int:
        box = plots.mapFromScene(axis.mapRectToScene(rect)).boundingRect()
        return sum(
            QColor(image.pixel(x, y)).lightness() < 200  # the text's grey on white
            for x in range(max(0, box.left()), min(image.width(), box.right() + 1))
            for y in range(max(0, box.top()), min(image.height(), box.bottom() + 1))
        )

    assert all(dark(rect) > 5 for rect, _ in labels)  # the text is there
    gaps = [a.adjusted(a.width(), 0, b.left() - a.right(), 0) for (a, _), (b, _) in zip(labels, labels[1:])]
    assert all(dark(gap.adjusted(2, 0, -2, 0)) == 0 for gap in gaps if gap.width() > 6)  # nothing else


def test_ticks_set_by_hand_are_drawn_by_pyqtgraph_itself(plots):
    axis = plots.plots[-1].getAxis("bottom")
    stream_to(plots, 12.0)
    plots.refresh()
    axis.setTicks([[(5.0, "five"), (7.5, "seven and a half")]])
    image = QPicture()
    painter = QPainter(image)
    axis.paint(painter, None, None)
    painter.end()
    assert axis.picture is not None and axis.picture.size() > 0  # pyqtgraph's picture, with its labels
    x0, x1 = plots.visible_range()
    assert x0 < 5.0 < 7.5 < x1
