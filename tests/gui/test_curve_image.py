"""The live plots' curves scrolled as an image: pixel for pixel what painting them all gives."""

from __future__ import annotations

import numpy as np
import pytest
from live_plots_helpers import shown_plots

from vgyro_gui.acquisition.live_session import LiveHistory
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.gui.acquisition.live_plots import LivePlots

RATE_HZ = 100.0


def stream(ring: RingBuffer, start: int, count: int, gyros: int, gap: int = 0) -> int:
    """Noisy gyros with spikes and steps, so that lines cross the plot in every direction; the
    first ``gap`` frames of the block never sent (a gap: the curves break there). Returns where the
    next block starts: after this one (the frames' times always increase, as the reader's do)."""
    index = np.arange(start + gap, start + count)
    rng = np.random.default_rng(start)
    rates = rng.normal(scale=0.1, size=(len(index), gyros)) + np.sin(index / 150.0)[:, None]
    rates[rng.random(len(index)) < 0.01] += 2.0
    ring.write(index / RATE_HZ, index / RATE_HZ, index, rates)
    return start + count


@pytest.mark.parametrize(("gyros", "gaps"), [(2, False), (12, False), (2, True)])
def test_a_minute_of_scrolling_gives_the_pixels_of_a_full_paint(qtbot, gyros, gaps):
    plots, ring, history = shown_plots(qtbot, gyros, 600, 20_000)
    sent = stream(ring, 0, 1_500, gyros)
    history.pull(ring)
    plots.set_history(history, 1.0 / RATE_HZ)
    scrolled = differing = broken = 0
    for step in range(60):  # a second of frames a step, in uneven blocks (with gaps: some begin late)
        gap = (5 + 11 * (step % 4)) if gaps and step % 5 == 2 else 0
        sent = stream(ring, sent, 40 + 37 * (step % 3), gyros, gap)
        history.pull(ring)
        plots.refresh()
        before = [bundle.image.full_paints for bundle in plots.bundles]
        cached = plots.grab().toImage()
        scrolled += sum(b.image.full_paints == n for b, n in zip(plots.bundles, before))
        broken += plots.bundles[0].connect is not None
        for bundle in plots.bundles:
            bundle.image.reset()
        full = plots.grab().toImage()
        a = np.frombuffer(cached.constBits(), np.uint8)
        b = np.frombuffer(full.constBits(), np.uint8)
        differing += int(np.count_nonzero(a != b))
    assert differing == 0
    # most redraws scrolled the image, with gaps too (the curves broken in most views)
    assert (broken > 30) == gaps and scrolled >= 0.8 * 60 * len(plots.bundles)


def _mask(image, colour: str) -> np.ndarray:
    """Where ``image`` (RGB32) has ``colour``."""
    pixels = np.frombuffer(image.constBits(), np.uint32).reshape(image.height(), image.bytesPerLine() // 4)
    return (pixels[:, : image.width()] & 0xFFFFFF) == int(colour.lstrip("#"), 16)


def _grown(mask: np.ndarray) -> np.ndarray:
    """``mask`` and its pixels' 8 neighbours."""
    padded = np.pad(mask, 1)
    h, w = mask.shape
    return np.any(
        [padded[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w] for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0
    )


def test_the_image_lands_where_the_curves_are_drawn_directly_in_a_window_within_a_window(qtbot, monkeypatch):
    from PySide6.QtWidgets import QVBoxLayout, QWidget

    from vgyro_gui.gui.acquisition.curve_image import CurveImage
    from vgyro_gui.gui.widgets.palette import gyro_colour

    gyros = 6
    window = QWidget()
    layout = QVBoxLayout(window)
    layout.setContentsMargins(37, 53, 11, 5)  # the plots away from the grabbed window's corner
    plots = LivePlots(n_gyros=gyros, window_s=10.0)
    layout.addWidget(plots)
    qtbot.addWidget(window)
    window.resize(950, 660)
    window.show()
    qtbot.waitExposed(window)
    ring, history = RingBuffer(5_000, gyros), LiveHistory(5_000, gyros)
    stream(ring, 0, 2_000, gyros)
    history.pull(ring)
    plots.set_history(history)
    through_image = window.grab().toImage()
    monkeypatch.setattr(CurveImage, "draw", lambda self, *args: False)  # the bundles draw them themselves
    plots.refresh()
    direct = window.grab().toImage()
    for i in range(gyros):
        ours, theirs = _mask(through_image, gyro_colour(i)), _mask(direct, gyro_colour(i))
        assert theirs.sum() > 1_000
        # the same lines, give or take the half pixel the image moves them by
        assert np.mean(_grown(ours)[theirs]) > 0.9 and np.mean(_grown(theirs)[ours]) > 0.9


def test_the_first_window_fills_from_the_left_on_a_fixed_axis_without_painting_it_again(qtbot):
    plots, ring, history = shown_plots(qtbot, 3, 500, 20_000)
    plots.set_history(history)
    rng = np.random.default_rng(5)
    rates = rng.normal(scale=0.1, size=(1_150, 3)) + [0.5, -0.2, 0.0]  # gyros at rest: noise on a bias
    sent, steps, full_paints = 0, 0, 0
    while sent < 900:  # 9 s of the 10 s window, in blocks of 0.3 s
        index = np.arange(sent, sent + 30)
        ring.write(index / RATE_HZ, index / RATE_HZ, index, rates[index])
        sent += 30
        history.pull(ring)
        before = sum(bundle.image.full_paints for bundle in plots.bundles)
        plots.refresh()
        cached = plots.grab().toImage()
        full_paints += sum(bundle.image.full_paints for bundle in plots.bundles) - before
        steps += 1
        assert plots.visible_range() == (0.0, 10.0)  # from the first frame on, not stretched
        for bundle in plots.bundles:
            bundle.image.reset()
        assert cached == plots.grab().toImage()  # what painting it all gives, pixel for pixel
    # painted whole only where a y axis was refitted to a new extreme, not at every redraw
    assert full_paints <= 0.25 * steps * len(plots.bundles)
    index = np.arange(sent, sent + 250)  # past the window: it follows the newest data
    ring.write(index / RATE_HZ, index / RATE_HZ, index, rates[index])
    history.pull(ring)
    plots.refresh()
    x0, x1 = plots.visible_range()
    bin_s = plots._bin_seconds(10.0)
    assert x1 - x0 == pytest.approx(10.0) and 11.49 < x1 <= 11.49 + bin_s + 1e-9


@pytest.mark.parametrize("breaks", [3, 40])  # run by run, and pyqtgraph's form beyond RUNS_MAX runs
def test_broken_curves_are_drawn_as_pyqtgraphs_form_for_gaps_draws_them(qapp, breaks):
    import pyqtgraph as pg
    from PySide6.QtGui import QImage, QPainter, QTransform

    from vgyro_gui.gui.acquisition.curve_image import curve_paths

    rng = np.random.default_rng(breaks)
    x = np.arange(1200) * 0.05
    ys = rng.normal(size=(1200, 3))
    connect = np.ones(1200, np.int32)
    connect[rng.choice(1199, breaks, replace=False)] = 0
    connect[[500, 501]] = 0  # a point alone between two gaps: no line to or from it

    def drawn(paths) -> np.ndarray:
        image = QImage(1228, 185, QImage.Format.Format_ARGB32_Premultiplied)
        image.fill(0)
        painter = QPainter(image)
        painter.setTransform(QTransform(20.0, 0.0, 0.0, -20.0, 0.5, 90.0))
        for colour, path in zip(("#ff0000", "#00ff00", "#0000ff"), paths):
            painter.setPen(pg.mkPen(colour, width=1))
            painter.drawPath(path)
        painter.end()
        return np.frombuffer(image.constBits(), np.uint32).copy()

    theirs = [pg.arrayToQPath(x, y, connect=connect, finiteCheck=False) for y in ys.T]
    assert np.array_equal(drawn(curve_paths(x, ys, connect)), drawn(theirs))
