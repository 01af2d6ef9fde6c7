"""The Allan tab and the Fusion tab on a recording with a temperature channel (issue 26): the
"Temperature compensation" checkboxes and the rate against temperature."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab

from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.gui.fusion.params import FusionParamsPanel
from vgyro_gui.io.loader import load_recording
from vgyro_gui.workspace.fusion_state import FusionState

RATE = 10.0
SAMPLES = 36_000  # 1 h
SENSITIVITY = 60.0  # deg/h/degC, on gyro1 only


@pytest.fixture(scope="module")
def thermal(tmp_path_factory):
    """gyro1 follows a 4 degC warming through 60 deg/h/degC, gyro2 does not; 1 h at 10 Hz."""
    effects = SensorEffects(thermal_deg_h_per_degc=SENSITIVITY, temp_swing_degc=4.0, temp_cycle_s=4 * 3600.0)
    t = np.arange(SAMPLES) / RATE
    warm = simulate_array([GyroNoise(N=0.5, B=2.0)], SAMPLES, RATE, seed=3, effects=effects)[:, 0]
    cold = simulate_array([GyroNoise(N=0.5, B=2.0)], SAMPLES, RATE, seed=4)[:, 0]
    table = np.column_stack([t, warm, cold, effects.temperature_degc(t)])
    path = tmp_path_factory.mktemp("thermal") / "thermal.csv"
    np.savetxt(path, table, delimiter=",", header="t,gyro1,gyro2,temp [C]", comments="", fmt="%.6g")
    return load_recording(path)


def test_the_panel_shows_each_gyros_rate_against_temperature_with_its_slope(qtbot, thermal):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, thermal)
        panel = tab.thermal_panel
        assert panel.isVisible() and tab.controls.temp_compensate.isEnabled()
        assert "thermal drift" in tab.controls.temp_compensate.toolTip()
        legend = panel.legend.text()
        assert "gyro1: " in legend and "gyro2: " in legend and "deg/h/°C" in legend
        fit = tab.analysis.gyros[0].thermal
        assert fit.sensitivity.value == pytest.approx(SENSITIVITY, rel=0.1)
        assert f"{fit.sensitivity.value:.3g} ± " in legend
        assert "not significant" in legend.split("<br>")[1]  # gyro2 does not follow it
        items = panel.plot.getPlotItem().listDataItems()
        assert len(items) == 4  # each gyro's block means and its fitted line
        means = items[0].getData()
        assert means[0].size == 32 and np.ptp(means[0]) > 3.0  # block means over the 4 degC warming


def test_the_drift_plot_shows_the_temperature_on_its_own_axis(qtbot, thermal):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, thermal)
        shown = tab.controls.drift_temperature
        assert shown.channel == "temp" and shown.curve.isVisible()
        assert tab.controls.drift.getPlotItem().getAxis("right").isVisible()
        t, means = shown.curve.getData()
        expected = thermal.aux["temp"][: len(thermal.t) // len(t) * len(t)]
        np.testing.assert_allclose(means, expected.reshape(len(t), -1).mean(axis=1))
        assert np.ptp(means) > 3.0  # the 4 degC warming, in degC (not scaled as a rate)
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        assert not tab.controls.drift_temperature.curve.isVisible()
        assert not tab.controls.drift.getPlotItem().getAxis("right").isVisible()


def test_the_compensation_checkbox_reanalyses_with_the_drift_removed(qtbot, thermal):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, thermal)
        before = tab.analysis.gyros[0].allan.adev[-1]
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.controls.temp_compensate.setChecked(True)
        assert tab.state.settings.temp_compensate and tab.controls.request().temp_compensate
        assert any("thermal model" in n and "gyro1" in n for n in tab.analysis.notes)
        assert tab.analysis.gyros[0].allan.adev[-1] < 0.5 * before  # the warming was most of it
        assert tab.session_state()["temp_compensate"] is True


def test_without_a_temperature_channel_the_checkbox_is_disabled_and_the_panel_hidden(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        assert not tab.controls.temp_compensate.isEnabled()
        assert "no temperature channel" in tab.controls.temp_compensate.toolTip()
        assert not tab.thermal_panel.isVisible()


def test_the_fusion_setting_is_declared_once_and_bound_to_its_checkbox(qtbot):
    state = FusionState()
    panel = FusionParamsPanel(state=state)
    qtbot.addWidget(panel)
    assert not panel.temp_compensate.isEnabled()
    panel.set_temperature_channel("temp")
    panel.temp_compensate.setChecked(True)
    assert state.settings.temp_compensate is True
    assert state.settings.to_session()["temp_compensate"] is True


def test_the_fusion_tab_cuts_its_input_again_with_the_thermal_drift_removed(qtbot, thermal):
    from fusion_helpers import RUN_TIMEOUT_MS

    from vgyro_gui.core.thermal import block_means
    from vgyro_gui.gui.fusion.tab import FusionTab

    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.show()
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.set_recording(thermal)
    assert tab.params.temp_compensate.isEnabled()
    raw = tab._input.data[:, 0].copy()
    tab.params.temp_compensate.setChecked(True)
    qtbot.waitUntil(lambda: "thermal model" in tab._input.note, timeout=RUN_TIMEOUT_MS)
    done = tab._input.data[:, 0]
    assert np.std(block_means(done)) < 0.2 * np.std(block_means(raw))  # the warming is gone
    np.testing.assert_array_equal(tab._input.data[:, 1], thermal.gyros[:, 1])  # gyro2 never followed it
    tab.shutdown()
