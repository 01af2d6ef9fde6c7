"""The Allan tab's checks on the noise model (issue 12): poor-fit warning, the model and residuals of
every gyro over its fitted taus, "simulate from these terms", a joint-fit range by hand, "apply these
ranges to all gyros", slope-fit ranges seeded from the data."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from allan_helpers import analyse, shown_tab, wait_fits

from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.gui.widgets.coefficient_table import WARNING_MARK
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import write_coefficients_csv, write_coefficients_json
from vgyro_gui.io.writer import write_recording

RATE = 100.0
SAMPLES = 60_000


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A band-limited quantized gyro, and a white-noise gyro with a slow sinusoid no IEEE term describes."""
    band = simulate_array(
        [GyroNoise(N=0.3, B=5.0)], SAMPLES, RATE, seed=4, effects=SensorEffects(lowpass_hz=8.0, lsb=0.02)
    )
    t = np.arange(SAMPLES) / RATE
    wavy = simulate_array([GyroNoise(N=0.3, B=5.0)], SAMPLES, RATE, seed=5)[:, 0] + 0.05 * np.sin(
        2 * np.pi * t / 40
    )
    path = tmp_path_factory.mktemp("rec") / "checks.csv"
    write_recording(path, t, np.column_stack([band[:, 0], wavy]), names=["filtered", "wavy"], rate_hz=RATE)
    return load_recording(path)


@pytest.fixture
def tab(qtbot, recording):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, recording)
        yield tab


def wait_checks(qtbot, panel) -> None:
    qtbot.waitUntil(lambda: not panel.checker.running, timeout=30_000)


def test_a_poor_fit_is_a_visible_warning_naming_the_gyro(qtbot, tab):
    panel = tab.fit_panel
    warning = panel.joint_controls.warning
    assert (
        warning.isVisible()
        and "wavy: poor fit" in warning.text()
        and "filtered: poor fit" not in warning.text()
    )
    panel.set_mode("joint")
    text = panel.table.text("wavy", "angle_random_walk")
    assert text.endswith(WARNING_MARK)
    cell = panel.table.item(1, 1)
    assert "poor fit" in cell.toolTip() and "p = " in cell.toolTip()
    assert not panel.table.text("filtered", "angle_random_walk").endswith(WARNING_MARK)


def test_joint_mode_draws_every_model_over_its_fitted_taus_and_every_residual(qtbot, tab):
    panel = tab.fit_panel
    panel.set_mode("joint")
    for g in tab.analysis.gyros:
        tau, adev = tab.plot.overlay_data(f"joint:model:{g.name}")
        drawn = tau[np.isfinite(adev)]
        assert drawn.min() >= g.joint.tau[0] * 0.99 and drawn.max() <= g.joint.tau[-1] * 1.01
    assert tab.analysis.gyros[0].joint.tau[0] > 0.01  # the filtered taus were left out
    assert len(tab.plot._residual_items) == 2 * len(tab.analysis.gyros)  # bars and dots per gyro


def test_simulate_from_these_terms_overlays_a_curve_per_gyro(qtbot, tab):
    panel = tab.fit_panel
    panel.set_mode("joint")
    assert panel.joint_controls.simulate_button.isEnabled()
    panel.joint_controls.simulate_button.click()
    wait_checks(qtbot, panel)
    for g in tab.analysis.gyros:
        tau, adev = tab.plot.overlay_data(f"simulated:{g.name}")
        assert tau.size == g.allan.tau.size and np.all(adev > 0)
        # where the model describes the data, the simulated curve lies on the measured one
        mid = (tau > 1.0) & (tau < 20.0)
        if not g.joint.rejected:
            assert np.allclose(adev[mid], g.allan.adev[mid], rtol=0.25)
    panel.set_mode("range")
    assert not [k for k in tab.plot.overlay_keys() if k.startswith("simulated:")]


def test_joint_fit_range_set_by_hand(qtbot, tab):
    panel = tab.fit_panel
    panel.set_mode("joint")
    edit = panel.joint_controls.range_edit
    edit.setText("0.5:100")
    edit.editingFinished.emit()
    wait_checks(qtbot, panel)
    for g in tab.analysis.gyros:
        joint = panel.joint(g.name)
        assert joint.tau[0] >= 0.5 and joint.tau[-1] <= 100 and joint.tau_range == (0.5, 100.0)
    edit.setText("100:1")
    edit.editingFinished.emit()
    assert "MIN:MAX" in panel.joint_controls.error
    edit.setText("")
    edit.editingFinished.emit()
    assert panel.joint("wavy") is tab.analysis.gyros[1].joint


def test_apply_these_ranges_to_all_gyros(qtbot, tab):
    panel = tab.fit_panel
    panel.set_active_gyro("filtered")
    panel.set_region("angle_random_walk", 0.64, 10.24)
    wait_fits(qtbot, tab)
    panel.joint_controls.apply_all_button.click()
    wait_fits(qtbot, tab)
    for name in ("filtered", "wavy"):
        r = panel.tau_range("angle_random_walk", name)
        assert r.enabled and (r.tau_min, r.tau_max) == pytest.approx((0.64, 10.24), rel=1e-6)
        assert panel.table.coefficient(name, "angle_random_walk").value is not None
    assert panel.table.coefficient("filtered", "angle_random_walk").value == pytest.approx(0.3, rel=0.15)


def test_unsuggested_ranges_start_on_the_data_past_the_bandwidth_cut(qtbot, tab):
    panel = tab.fit_panel
    g = tab.analysis.gyros[0]
    for term in ("quantization", "angle_random_walk", "rate_random_walk", "rate_ramp"):
        r = panel.tau_range(term, g.name)
        assert g.allan.tau[0] <= r.tau_min < r.tau_max <= g.allan.tau[-1]
        if not r.enabled:
            assert r.tau_min >= g.joint.tau[0] * (1 - 1e-9)


def test_a_gyro_stuck_for_half_its_record_has_every_fitted_term_flagged(qtbot, tmp_path):
    x = simulate_array([GyroNoise(N=0.3), GyroNoise(N=0.3)], 20_000, RATE, seed=6)
    x[10_000:, 1] = x[10_000, 1]
    path = tmp_path / "stuck.csv"
    write_recording(path, np.arange(20_000) / RATE, x, names=["good", "stuck"], rate_hz=RATE)
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(path))
        panel = tab.fit_panel
        wait_fits(qtbot, tab)
        for mode in ("range", "joint"):
            panel.set_mode(mode)
            assert panel.table.text("stuck", "angle_random_walk").endswith(WARNING_MARK), mode
            assert "stuck or clipped samples" in panel.table.item(1, 1).toolTip()
            assert not panel.table.text("good", "angle_random_walk").endswith(WARNING_MARK)
            # the ⚠ travels into the exports: the CSV's flags column and the JSON's flags (#33)
            csv_path, json_path = tmp_path / f"{mode}.csv", tmp_path / f"{mode}.json"
            export = tab.coefficient_export()
            write_coefficients_csv(csv_path, export)
            write_coefficients_json(json_path, export)
            lines = [line for line in csv_path.read_text().splitlines() if not line.startswith("#")]
            rows = {(r["gyro"], r["term"]): r for r in csv.DictReader(lines)}
            assert "stuck" in rows[("stuck", "angle_random_walk")]["flags"], mode
            assert "stuck" not in rows[("good", "angle_random_walk")]["flags"], mode
            gyros = {g["name"]: g for g in json.loads(json_path.read_text())["gyros"]}
            assert "stuck samples" in gyros["stuck"]["flags"]["angle_random_walk"], mode
