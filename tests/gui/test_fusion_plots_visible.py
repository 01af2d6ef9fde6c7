"""The Fusion plots show their point: VG1 and VG2 both visible, a y range without the filters' start-up
transient, legends off the data (in the report's figures too), no crosshair in the report."""

from __future__ import annotations

import numpy as np
import pytest
from fusion_helpers import fused_tab, outputs_of
from PySide6.QtCore import QByteArray
from PySide6.QtGui import QImage

from vgyro_gui.gui.fusion.plots import padded_range
from vgyro_gui.gui.fusion.report import figure_png


@pytest.fixture
def tab(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    yield tab
    tab.shutdown()


def _pen(item):
    return item.opts["pen"]


def test_vg1_is_drawn_narrow_over_a_broad_translucent_vg2_on_every_page(tab):
    p = tab.plots
    pairs = [p.compare_curves, *[(vg1, vg2) for vg1, vg2, _raw in p._drift_curves]]
    pairs += [(p._running_curves["vg1"], p._running_curves["vg2"])]
    pairs += [(p._dynamic_curves["vg1"], p._dynamic_curves["vg2"])]
    pairs += [(p.allan.curve_item("VG1"), p.allan.curve_item("VG2"))]
    for vg1, vg2 in pairs:
        assert vg1.zValue() > vg2.zValue()
        assert _pen(vg2).widthF() >= 2 * _pen(vg1).widthF()
        assert _pen(vg2).color().alpha() < 255 and _pen(vg1).color().alpha() == 255
        assert _pen(vg1).color().rgb() != _pen(vg2).color().rgb()


def test_the_compare_range_leaves_the_warm_up_out(tab):
    r = outputs_of(tab)
    lo, hi = tab.plots.compare.viewRange()[1]
    after = np.concatenate([r.vg1[r.warmup_samples :], r.vg2[r.warmup_samples :]])
    assert lo <= after.min() and after.max() <= hi  # everything after the warm-up in view
    assert (lo, hi) == pytest.approx(padded_range(after.min(), after.max()))
    assert after.min() < r.vg1[: r.warmup_samples].min() or r.vg1[: r.warmup_samples].max() > after.max()
    region = tab.plots._compare_warmup.getRegion()
    assert region == pytest.approx((0.0, r.warmup_samples / r.rate_hz))  # shaded, so the clip is explained


def test_legends_sit_above_the_data_on_a_white_ground_and_go_into_the_report(tab):
    p = tab.plots
    figures = dict(p.figures())
    for plot, title in (
        (p.compare, "VG1 against VG2"),
        (p.arma, "ARMA model against VG1's output"),
        (p.running, "Running 1σ of each output"),
        (p.dynamic, "Dynamic check: turntable profile"),
    ):
        legend = plot.legend
        assert legend.items, title
        assert not legend.sceneBoundingRect().intersects(plot.vb.sceneBoundingRect()), title
        assert legend.opts["brush"].color().alpha() > 200
        assert legend.parentItem() is figures[title]  # the exported figure holds the legend


def test_the_report_figure_of_the_allan_page_has_no_crosshair(tab):
    allan = tab.plots.allan
    allan.move_crosshair(1.0, 0.01)
    shown = figure_png(allan.plot)
    assert allan._vline.isVisible()
    allan._vline.hide()
    allan._hline.hide()
    hidden = figure_png(allan.plot)
    image = QImage.fromData(QByteArray(shown))
    assert not image.isNull() and image == QImage.fromData(QByteArray(hidden))
