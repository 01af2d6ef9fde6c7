"""AllanPlot.add_curve: a curve drawn again in its style takes the new data in its own items."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg

from vgyro_gui.core.allan import allan_deviation
from vgyro_gui.gui.widgets.allan_plot import AllanPlot


def _allan(seed: int, scale: float = 1.0):
    x = scale * np.random.default_rng(seed).standard_normal(20_000)
    return allan_deviation(x, 100.0, taus="octave")


def test_a_curve_drawn_again_in_its_style_keeps_its_items_and_takes_the_new_data(qtbot):
    plot = AllanPlot()
    qtbot.addWidget(plot)
    plot.add_curve("g1", _allan(1), "#1f77b4")
    plot.add_curve("g2", _allan(2), "#ff7f0e")
    item = plot.curve_item("g1")
    band = plot._curves["g1"].band
    plot.set_overlay("fit:g1", np.array([0.1, 1.0]), np.array([1.0, 0.3]), pg.mkPen("k"), owner="g1")
    plot.set_curve_visible("g1", False)

    newer = _allan(3, scale=5.0)
    plot.add_curve("g1", newer, "#1f77b4")
    assert plot.curve_item("g1") is item and plot._curves["g1"].band is band
    x, y = item.getData()
    np.testing.assert_allclose(y, np.log10(newer.adev * plot.scale))  # drawn on log axes
    ok = np.isfinite(newer.lo) & np.isfinite(newer.hi)
    np.testing.assert_allclose(band.curves[0].getData()[1], np.log10(newer.lo[ok] * plot.scale))
    assert "fit:g1" not in plot._overlays  # what it owned went, as with a replaced curve
    assert plot.curve_names() == ["g1", "g2"]


def test_a_curve_drawn_again_in_another_style_gets_new_items(qtbot):
    plot = AllanPlot()
    qtbot.addWidget(plot)
    plot.add_curve("g1", _allan(1), "#1f77b4")
    item = plot.curve_item("g1")
    for style in (
        {"color": "#ff7f0e"},
        {"width": 3.0},
        {"dash": (4.0, 2.0)},
        {"symbols": False},
        {"band": False},
    ):
        plot.add_curve("g1", _allan(1), **{"color": "#1f77b4", **style})
        assert plot.curve_item("g1") is not item
        item = plot.curve_item("g1")
        plot.add_curve("g1", _allan(1), "#1f77b4")  # back to the first style: new items again
        assert plot.curve_item("g1") is not item
        item = plot.curve_item("g1")
    assert plot._curves["g1"].band is not None and plot.curve_names() == ["g1"]


def test_a_legend_taller_than_its_share_of_the_plot_hides_and_shows_again_when_it_fits(qtbot):
    """24 gyros' legend covered the curves (a real MIMU4444 board in the Allan tab): with ``legend_share``
    it shows only while it fits; by default it always shows."""
    plot, plain = AllanPlot(legend_share=0.5), AllanPlot()
    for p in (plot, plain):
        qtbot.addWidget(p)
        p.resize(800, 500)
        p.show()
    qtbot.waitExposed(plot)
    for p in (plot, plain):
        for i in range(3):
            p.add_curve(f"g{i}", _allan(i), "#1f77b4")
    assert plot.legend.isVisible() and plain.legend.isVisible()
    for p in (plot, plain):
        for i in range(3, 24):
            p.add_curve(f"g{i}", _allan(i), "#1f77b4")
    assert plot.legend.boundingRect().height() > 0.5 * plot.plot.getViewBox().height()
    assert not plot.legend.isVisible() and plain.legend.isVisible()
    for i in range(3, 24):
        plot.remove_curve(f"g{i}")
    assert plot.legend.isVisible()  # 3 entries again
    plot.set_overlay("m", np.array([0.1, 1.0]), np.array([1.0, 0.3]), pg.mkPen("k"), legend="joint model")
    plot.resize(800, 150)  # a short plot: 4 entries cover more than half of it (the resize refits)
    qtbot.waitUntil(lambda: not plot.legend.isVisible(), timeout=2000)
