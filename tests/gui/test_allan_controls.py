"""The Allan tab's controls and plot widget: detrend, sample range, grid, units, crosshair, formatting."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab, wait_fits

from vgyro_gui.core.analysis import DETREND_NOTE
from vgyro_gui.core.noise.terms import Coefficient
from vgyro_gui.core.recording import Gap, Recording
from vgyro_gui.gui.allan.drift_preview import drift_preview
from vgyro_gui.io.results import format_coefficient
from vgyro_gui.workspace.selection import select_range


@pytest.fixture
def loaded(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        yield tab


def _rerun(qtbot, tab, change) -> object:
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
        change()
    wait_fits(qtbot, tab)
    return blocker.args[0]


def test_the_paper_detrend_is_one_click_away_and_noted(qtbot, loaded):
    assert loaded.controls.request().detrend_order is None
    analysis = _rerun(qtbot, loaded, loaded.controls.paper_button.click)
    assert analysis.settings.detrend_order == 3
    assert any(DETREND_NOTE in note for note in analysis.notes)
    assert DETREND_NOTE in loaded.status.text()


def test_a_sample_range_analyses_only_those_samples(qtbot, loaded):
    analysis = _rerun(qtbot, loaded, lambda: loaded.controls.set_sample_range(30.0, 89.995))
    assert analysis.samples == 6000
    assert loaded.controls.request().t_start == pytest.approx(30.0)
    analysis = _rerun(qtbot, loaded, loaded.controls.whole_button.click)
    assert analysis.samples == 18000 and loaded.controls.request().t_start is None


def test_the_log_grid_and_the_rate_reach_the_core(qtbot, loaded):
    analysis = _rerun(qtbot, loaded, lambda: loaded.controls.set_grid("log", 20))
    assert analysis.settings.taus == "log:20"
    tau = analysis.gyros[0].allan.tau
    steps = np.diff(np.log10(tau[tau >= 1.0]))  # beyond m = 100 the integer m do not crowd the grid
    assert len(tau) > 40 and np.allclose(steps, 0.05, atol=2e-3)

    def halve_rate():
        loaded.controls.rate.setValue(50.0)
        loaded.controls.rate.editingFinished.emit()

    analysis = _rerun(qtbot, loaded, halve_rate)
    assert analysis.rate_hz == 50.0 and analysis.gyros[0].allan.tau[0] == pytest.approx(0.02)


def test_units_rescale_the_curves_without_recomputing(loaded):
    before = loaded.analysis
    loaded.controls.units.setCurrentText("deg/s")
    assert loaded.analysis is before and not loaded.runner.running
    g = before.gyros[0]
    np.testing.assert_allclose(10 ** loaded.plot.curve_item("gyro1").getData()[1], g.allan.adev)
    assert "deg/s" in loaded.plot.plot.getAxis("left").labelText


def test_the_crosshair_reads_each_curve(loaded):
    loaded.plot.move_crosshair(1.0, 20.0)
    text = loaded.plot.readout.text()
    assert text.startswith("τ = 1 s")
    g = loaded.analysis.gyros[0]  # octave grid: 1 s lies between 0.64 s and 1.28 s, read log-log
    value = np.exp(np.interp(0.0, np.log(g.allan.tau), np.log(g.allan.adev))) * 3600.0
    assert f"gyro1 {value:.4g}" in text
    loaded._show_boxes["gyro1"].setChecked(False)
    loaded.plot.move_crosshair(1.0, 20.0)
    assert "gyro1" not in loaded.plot.readout.text()


def test_select_range_reindexes_gaps_and_sets_the_rate():
    t = np.r_[np.arange(100), np.arange(150, 250)] / 10.0
    rec = Recording(None, t, np.zeros((200, 2)), ("a", "b"), 10.0, gaps=(Gap(100, 9.9, 15.0, 50),))
    part = select_range(rec, 5.0, 20.0, 20.0)
    assert part.t[0] == 5.0 and part.t[-1] == 20.0 and part.rate_hz == 20.0
    assert [g.index for g in part.gaps] == [50]
    assert select_range(rec, 16.0, None).gaps == ()


def test_drift_preview_is_block_means():
    t = np.arange(10_000) / 100.0
    x = np.column_stack([np.arange(10_000.0), np.ones(10_000)])
    tm, means = drift_preview(t, x, points=100)
    assert means.shape == (100, 2)
    assert means[0, 0] == pytest.approx(49.5) and tm[0] == pytest.approx(0.495)


@pytest.mark.parametrize(
    ("coefficient", "text"),
    [
        (Coefficient(0.35462, 0.00934, None, "deg/h^0.5"), "0.3546 ± 0.0093"),
        (Coefficient(238.06, 62.09, None, "deg/h^1.5"), "238 ± 62"),
        (Coefficient(9.9636e-4, 7.44e-6, None, "deg"), "0.0009964 ± 0.0000074"),
        (Coefficient(3.0e-9, 1.0e-10, None, "deg"), "3.00e-09 ± 1.0e-10"),
        (Coefficient(2.5e7, 3.1e5, None, "deg/h^2"), "2.500e+07 ± 3.1e+05"),
        (Coefficient(None, None, 156.43, "deg/h^1.5"), "≤ 156 (2σ bound)"),
        (Coefficient(None, None, None, "deg/h"), "—"),
        (None, "—"),
    ],
)
def test_coefficients_are_rounded_to_their_uncertainty(coefficient, text):
    assert format_coefficient(coefficient) == text


def test_a_file_s_drift_means_are_found_by_its_reading_worker():
    from vgyro_gui import assets
    from vgyro_gui.gui.allan import drift_preview as previews
    from vgyro_gui.gui.analysis_service import read_recording

    rec = read_recording(assets.resource_path(assets.SAMPLE_RECORDING))  # what the loading worker runs
    assert rec in previews._GYRO_DRIFT  # the GUI thread will not average the record when it draws
    t, means = previews.gyro_drift(rec)
    expected = drift_preview(rec.t, rec.gyros)
    np.testing.assert_array_equal(t, expected[0])
    np.testing.assert_array_equal(means, expected[1])
