"""The Allan tab on the sample recording: plot, slope fits against the core, joint fit, cancel, live view."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab, wait_fits

from vgyro_gui.core.noise.fit import fit_range
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.core.recording import Recording
from vgyro_gui.gui.widgets.coefficient_table import WARNING_MARK
from vgyro_gui.io.results import format_coefficient

N = "angle_random_walk"


@pytest.fixture
def tab(qtbot):
    with shown_tab(qtbot) as widget:
        yield widget


@pytest.fixture
def loaded(qtbot, tab):
    analyse(qtbot, tab, sample_recording())
    return tab


def test_the_sample_is_plotted_in_deg_per_hour_with_bands(loaded):
    names = list(sample_recording().names)
    assert loaded.plot.curve_names() == names
    for g in loaded.analysis.gyros:
        x, y = loaded.plot.curve_item(g.name).getData()
        np.testing.assert_allclose(10**y, g.allan.adev * 3600.0)  # getData is log10 in log mode
        band = loaded.plot._curves[g.name].band
        assert band is not None and band.isVisible()
    # the suggested N range of gyro1 is fitted, and the table shows the core's number for it
    r = loaded.fit_panel.tau_range(N, "gyro1")
    assert r.enabled
    allan = loaded.analysis.gyros[0].allan
    expected = fit_range(allan, N, r.tau_min, r.tau_max).coefficient
    assert loaded.fit_panel.table.coefficient("gyro1", N).value == pytest.approx(expected.value, rel=1e-12)
    assert loaded.fit_panel.table.text("gyro1", N) == format_coefficient(expected)


def test_moving_a_region_refits_with_the_core_value(qtbot, loaded):
    panel, allan = loaded.fit_panel, loaded.analysis.gyros[0].allan
    before = panel.table.coefficient("gyro1", N).value
    region = panel.regions[N]
    lo, hi = math.log10(0.05), math.log10(2.0)
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
        region.setRegion((lo, hi))  # pyqtgraph emits sigRegionChangeFinished, as at the end of a drag
    expected = fit_range(allan, N, 10**lo, 10**hi)
    shown = panel.table.coefficient("gyro1", N)
    assert shown.value == pytest.approx(expected.coefficient.value, rel=1e-12)
    assert shown.sigma == pytest.approx(expected.coefficient.sigma, rel=1e-12)
    assert abs(shown.value - before) > 0.1 * before  # the short-tau range really gives another value
    # ... where quantization bends the curve: the slope is rejected, its sigma scaled, the cell flagged
    assert expected.rejected and panel.table.text("gyro1", N).endswith(WARNING_MARK)
    payload = dict(blocker.args[0])
    assert payload["gyro1"].angle_random_walk.value == pytest.approx(expected.coefficient.value, rel=1e-12)
    # the reference line goes through the fit: slope -1/2 at the fitted level, over the range
    tau, adev = loaded.plot.overlay_data(f"range:{N}")
    np.testing.assert_allclose(tau, [10**lo, 10**hi])
    np.testing.assert_allclose(adev, expected.level * tau**-0.5)


def test_a_drag_is_previewed_without_emitting_the_coefficients(qtbot, loaded):
    panel, allan = loaded.fit_panel, loaded.analysis.gyros[0].allan
    emitted = []
    loaded.noise_terms_changed.connect(emitted.append)
    region = panel.regions[N]
    lo = region.getRegion()[0]
    for hi in (0.5, 0.7, 0.9):  # moving a line alone is a drag in progress (sigRegionChanged only)
        region.lines[1].setValue(hi)
    expected = fit_range(allan, N, 10**lo, 10**0.9).coefficient.value
    qtbot.waitUntil(
        lambda: panel.table.coefficient("gyro1", N).value == pytest.approx(expected), timeout=5000
    )
    assert emitted == []


def test_ticking_a_term_without_suggestion_fits_its_default_range(qtbot, loaded):
    panel = loaded.fit_panel
    assert not panel.checks["rate_random_walk"].isChecked()
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.checks["rate_random_walk"].setChecked(True)
    r = panel.tau_range("rate_random_walk")
    expected = fit_range(loaded.analysis.gyros[0].allan, "rate_random_walk", r.tau_min, r.tau_max)
    assert panel.table.coefficient("gyro1", "rate_random_walk").value == pytest.approx(
        expected.coefficient.value
    )
    assert panel.regions["rate_random_walk"].isVisible()


def test_each_gyro_keeps_its_own_ranges_and_reset_restores_the_suggestions(qtbot, loaded):
    panel = loaded.fit_panel
    suggested = panel.tau_range(N, "gyro2")
    panel.set_active_gyro("gyro2")
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.set_region(N, 0.02, 0.3)
    assert panel.tau_range(N, "gyro2").tau_max == pytest.approx(0.3)
    assert panel.tau_range(N, "gyro1") == loaded.fit_panel.tau_range(N, "gyro1")
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.reset_button.click()
    assert panel.tau_range(N, "gyro2") == suggested
    g2 = loaded.analysis.gyros[1]
    expected = fit_range(g2.allan, N, suggested.tau_min, suggested.tau_max).coefficient.value
    assert panel.table.coefficient("gyro2", N).value == pytest.approx(expected, rel=1e-12)


def test_joint_mode_shows_model_contributions_and_residuals(qtbot, loaded):
    panel = loaded.fit_panel
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=5000) as blocker:
        panel.joint_button.click()
    assert panel.mode == "joint"
    g1 = loaded.analysis.gyros[0]
    for t in TERMS:
        assert panel.table.coefficient("gyro1", t) == g1.joint.terms[t]
    assert dict(blocker.args[0])["gyro1"] == g1.joint.terms
    tau, adev = loaded.plot.overlay_data("joint:model:gyro1")
    np.testing.assert_allclose(adev, g1.joint.model_adev(tau))
    assert any(k.startswith("joint:term:") for k in loaded.plot.overlay_keys())
    assert loaded.plot.residual_plot.scene() is not None
    assert not any(region.isVisible() for region in panel.regions.values())
    assert not any(k.startswith("range:") for k in loaded.plot.overlay_keys())
    panel.range_button.click()
    assert panel.regions[N].isVisible() and loaded.plot.residual_plot.scene() is None


def test_hiding_a_gyro_hides_its_curve_band_and_lines(loaded):
    loaded._show_boxes["gyro1"].setChecked(False)
    assert not loaded.plot.is_curve_visible("gyro1")
    assert not loaded.plot._overlays[f"range:{N}"].item.isVisible()
    assert loaded.plot.is_curve_visible("gyro2")


def test_a_long_computation_is_cancelled_and_the_window_stays_responsive(qtbot, tab):
    samples = 10_000_000
    rng = np.random.default_rng(1)
    big = Recording(None, np.arange(samples) / 100.0, rng.normal(0.0, 0.1, (samples, 1)), ("big",), 100.0)
    ticks = []
    timer_id = tab.startTimer(20)
    tab.timerEvent = lambda event: ticks.append(event.timerId())
    with qtbot.waitSignal(tab.runner.progress, timeout=ANALYSIS_TIMEOUT_MS):
        tab.set_recording(big)
    assert tab.cancel_button.isVisible() and tab.progress.isVisible()
    assert all(len(c.getData()[0]) <= 600 for c in tab.controls._drift_curves)  # only block means drawn
    qtbot.waitUntil(lambda: len(ticks) >= 5, timeout=5000)  # the event loop runs during the sweep
    with qtbot.waitSignal(tab.runner.cancelled, timeout=ANALYSIS_TIMEOUT_MS):
        tab.cancel_button.click()
    tab.killTimer(timer_id)
    assert tab.analysis is None
    assert "cancelled" in tab.status.text()
    assert not tab.cancel_button.isVisible()


def test_follow_live_drops_stale_requests(qtbot, tab):
    rec = sample_recording()

    def grown(samples: int) -> Recording:
        return Recording(None, rec.t[:samples], rec.gyros[:samples], rec.names, rec.rate_hz)

    tab.follow_live(grown(6000))
    assert tab.recording is None  # not followed unless ticked
    tab.follow.setChecked(True)
    ready = []
    tab.analysis_ready.connect(ready.append)
    tab.follow_live(grown(6000))
    tab.follow_live(grown(9000))  # waits behind the running analysis...
    tab.follow_live(grown(12000))  # ...and is replaced by the newer one
    qtbot.waitUntil(lambda: len(ready) == 2 and not tab.runner.running, timeout=ANALYSIS_TIMEOUT_MS)
    wait_fits(qtbot, tab)
    assert [a.samples for a in ready] == [6000, 12000]
    assert tab.controls.sample_range()[1] == pytest.approx(rec.t[11999])
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
        tab.follow_live(grown(50))  # too short: said in the status line, no dialog
        tab.follow_live(grown(rec.samples))
    assert blocker.args[0].samples == rec.samples


def test_a_live_analysis_runs_in_a_process_of_low_priority_and_a_file_s_in_the_window(
    qtbot, tab, monkeypatch
):
    """In the window's process a live analysis of 24 gyros at 1 kHz held the GIL and the cores the
    Acquisition tab's redraw needed: it runs in the analysis process (nice 19, all cores but one);
    an opened file's runs in the window's process on every core."""
    import psutil

    import vgyro_gui.gui.analysis_service as service
    from vgyro_gui.core.analysis_process import IDLE_POLICY, NICENESS, AnalysisProcess

    in_window, in_process = [], []
    real_analysis, real_process = service.analyze_recording, AnalysisProcess.analyse

    def spied(recording, settings, progress=None, cores=None):
        in_window.append(cores)
        return real_analysis(recording, settings, progress, cores)

    def spied_process(self, recording, settings, progress=None, cores=None):
        in_process.append(cores)
        return real_process(self, recording, settings, progress, cores)

    monkeypatch.setattr(service, "analyze_recording", spied)
    monkeypatch.setattr(AnalysisProcess, "analyse", spied_process)
    rec = sample_recording()
    tab.follow.setChecked(True)
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as live:
        tab.follow_live(Recording(None, rec.t[:6000], rec.gyros[:6000], rec.names, rec.rate_hz))
    assert in_process == [service.live_analysis_cores()] and in_window == []
    child = tab.runner.live_process_pid
    assert child is not None and child != os.getpid()
    assert psutil.Process(child).nice() >= min(19, psutil.Process().nice() + NICENESS)
    assert os.sched_getscheduler(child) == IDLE_POLICY
    wait_fits(qtbot, tab)
    tab.follow.setChecked(False)
    analyse(qtbot, tab, Recording(None, rec.t[:6000], rec.gyros[:6000], rec.names, rec.rate_hz))
    assert in_window == [None] and len(in_process) == 1
    for a, b in zip(live.args[0].gyros, tab.analysis.gyros):  # the same numbers either way
        np.testing.assert_array_equal(a.allan.adev, b.allan.adev)
        assert a.joint.terms.to_dict() == b.joint.terms.to_dict()


def test_a_range_whose_points_reject_the_slope_is_flagged(qtbot, loaded):
    panel = loaded.fit_panel
    assert "⚠" not in panel.table.text("gyro1", N)  # the suggested N range follows slope -1/2
    with qtbot.waitSignal(loaded.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.set_region("rate_random_walk", 0.02, 1.0)  # a +1/2 line where the data fall as -1/2 or -1
    assert panel.table.text("gyro1", "rate_random_walk").endswith("⚠")
    assert "does not follow slope +0.5" in panel.table.item(0, TERMS.index("rate_random_walk")).toolTip()
