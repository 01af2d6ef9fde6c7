"""The Fusion tab's long curves drawn from the worker's levels (gui/fusion/level_curve.py): at about two
points a pixel, a one-sample spike on screen at the whole record and zoomed in, more detail when zoomed."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.gui.fusion.plots import FusionPlots
from vgyro_gui.gui.fusion.run_drawing import PreviewFrame, run_start

RATE_HZ = 100.0
SAMPLES = 600_000  # past FINE_BINS: bins of 3 samples at the finest level
SPIKE = 345_678


@pytest.fixture
def plots(qtbot):
    rng = np.random.default_rng(11)
    fused = rng.normal(0.0, 0.02, (SAMPLES, 2))
    fused[SPIKE, 1] = 1.5  # one sample, on the second gyro
    plots = FusionPlots()
    qtbot.addWidget(plots)
    plots.resize(1200, 900)
    plots.show()
    qtbot.waitExposed(plots)
    start = run_start(fused, RATE_HZ, warmup=6_000)
    plots.show_partial(PreviewFrame("vg1", start, {}, {}, {}, None))
    return plots


def test_the_raw_drift_is_drawn_at_the_plots_width_with_its_one_sample_spike(plots):
    raw = plots._drift_curves[1][2]
    width = raw.getViewBox().width()
    assert 0 < raw.yData.size <= 4 * width + 8  # not 600,000 points
    assert raw.yData.max() == pytest.approx(1.5, rel=1e-6)
    assert raw.xData[0] == 0.0 and raw.xData[-1] >= (SAMPLES - 10) / RATE_HZ  # the whole record


def test_zoomed_in_the_bins_are_finer_and_the_spike_still_shows(plots, qtbot):
    raw = plots._drift_curves[1][2]
    whole_step = np.diff(raw.xData).max()
    at = SPIKE / RATE_HZ
    plots._gyro_plots[1].setXRange(at - 30.0, at + 30.0, padding=0)  # as a zoom with the mouse
    qtbot.waitUntil(lambda: raw.xData[0] > 1.0)  # redrawn for the view
    assert np.diff(raw.xData).max() < whole_step / 20
    assert raw.xData[0] <= at - 30.0 and raw.xData[-1] >= at + 30.0
    assert raw.yData.max() == pytest.approx(1.5, rel=1e-6)
    other = plots._drift_curves[0][2]  # x-linked: the other gyro's plot follows the zoom
    assert other.xData[0] > 1.0 and other.yData.max() < 0.2
