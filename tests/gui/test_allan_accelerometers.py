"""The Allan tab on accelerometers (#28): the sensor-kind choice, acceleration units, the slope panel and
table in IEEE Std 1293 names and units, the exports, the Fusion tab's terms left the gyros', the
Kalibr dialog filled from the shown fit, and the kind kept by a session."""

from __future__ import annotations

import json
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab, wait_fits

from vgyro_gui.core.channel_kinds import STANDARD_GRAVITY
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.workspace.allan_state import KIND_UNITS, AllanSettings

#: the axes' simulated terms, as a gyro in deg/s would be: N in m/s/h^0.5, K in m/s/h^1.5
AXES = {"acc_x": GyroNoise(N=0.12, K=60.0), "acc_y": GyroNoise(N=0.2, K=30.0), "acc_z": GyroNoise(N=0.1)}


@lru_cache(maxsize=1)
def imu_recording():
    """The sample's three gyros with three simulated accelerometer axes (gravity on z), m/s^2."""
    base = sample_recording()
    acc = simulate_array(tuple(AXES.values()), base.samples, base.rate_hz, seed=3)
    acc[:, 2] += STANDARD_GRAVITY
    return replace(base, aux={name: acc[:, i] for i, name in enumerate(AXES)})


def show_accelerometers(qtbot, tab) -> None:
    """Choose "accelerometers" as the user does and wait for their analysis and fits."""
    combo = tab.controls.kind
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        combo.setCurrentIndex(combo.findData("accelerometer"))
    wait_fits(qtbot, tab)


@pytest.fixture
def imu_tab(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, imu_recording())
        yield tab


def test_the_choice_shows_only_with_accelerometers(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        assert tab.controls.kind_row.isHidden() and not tab.showing_accelerometers()
        tab.state.set_kind("accelerometer")  # none to show: stays on the gyros
        assert tab.state.settings.kind == "gyro"
        analyse(qtbot, tab, imu_recording())
        assert not tab.controls.kind_row.isHidden() and tab.controls.kind.currentData() == "gyro"
        assert "acc_x, acc_y, acc_z" in tab.controls.kind.toolTip()


def test_the_switch_draws_fits_and_names_the_accelerometers_in_their_units(qtbot, imu_tab):
    tab = imu_tab
    gyro_terms = tab.workspace.noise_terms
    assert gyro_terms.names == ("gyro1", "gyro2", "gyro3")
    show_accelerometers(qtbot, tab)
    assert tab.plot.curve_names() == list(AXES) and tab.plot.units == "mg"
    assert tab.controls.units.currentText() == "mg"
    assert [tab.controls.units.itemText(i) for i in range(3)] == list(KIND_UNITS["accelerometer"])
    assert "[mg]" in tab.plot.plot.getAxis("left").labelText
    assert tab.controls.drift.getAxis("left").labelText == "acc − mean [mg]"
    _, means = tab.controls._drift_data  # about each axis's mean: gravity on z does not flatten x, y
    assert np.abs(np.nanmean(means, axis=0)).max() < 1e-3 * STANDARD_GRAVITY
    assert tab.fit_group.title() == "Noise terms (IEEE Std 1293)"
    assert "acceleration random walk (K)" in tab.controls.detrend_note.text()
    assert "velocity random walk" in tab.fit_panel.checks["angle_random_walk"].text()
    assert "acceleration random walk" in tab.fit_panel.checks["rate_random_walk"].text()
    assert "m/s/h^0.5" in tab.fit_panel.checks["angle_random_walk"].toolTip()
    table = tab.fit_panel.table
    headers = [table.horizontalHeaderItem(c).text() for c in range(5)]
    assert headers == ["Q [m/s]", "N [m/s/√h]", "B [mg]", "K [m/s/h^1.5]", "R [m/s/h²]"]
    # the curve in mg is the analysis's m/s^2 times 1000/g0
    allan = tab.analysis.gyros[0].allan
    np.testing.assert_allclose(tab.plot.curve_item("acc_x").yData, allan.adev * 1e3 / STANDARD_GRAVITY)
    tips = [table.item(r, c).toolTip() for r in range(3) for c in range(5)]
    assert all("deg" not in tip for tip in tips) and any("velocity random walk" in tip for tip in tips)
    tab.fit_panel.set_mode("joint")
    for name, simulated in AXES.items():  # the simulated velocity random walk, in its own unit
        assert tab.fit_panel.table.coefficient(name, "angle_random_walk").value == pytest.approx(
            simulated.N, rel=0.1
        )
    b = tab.analysis.gyros[0].joint.terms["bias_instability"]
    shown_b = b.value if b.value is not None else b.upper_bound
    in_mg = shown_b * 1000 / 3600 / STANDARD_GRAVITY  # m/s/h -> mg
    assert f"{in_mg:.3g}" in table.text("acc_x", "bias_instability")
    assert tab.workspace.noise_terms == gyro_terms  # the Fusion tab keeps the gyros' terms
    tab.state.set(units="ug")
    assert tab.plot.units == "ug" and "[µg]" in tab.plot.plot.getAxis("left").labelText
    tab.plot.move_crosshair(1.0, 100.0)
    assert "σ = 100 µg" in tab.plot.readout.text()


def test_each_kind_keeps_its_fit_view_and_back_to_gyros_publishes_again(qtbot, imu_tab):
    tab = imu_tab
    tab.fit_panel.set_active_gyro("gyro2")
    tab.fit_panel.set_region("angle_random_walk", 0.05, 2.0)
    wait_fits(qtbot, tab)
    moved = tab.fit_panel.tau_range("angle_random_walk", "gyro2")
    show_accelerometers(qtbot, tab)
    tab.fit_panel.set_mode("joint")
    combo = tab.controls.kind
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        combo.setCurrentIndex(combo.findData("gyro"))
    wait_fits(qtbot, tab)
    assert tab.plot.curve_names() == ["gyro1", "gyro2", "gyro3"] and tab.plot.units == "deg/h"
    assert tab.fit_panel.mode == "range" and tab.fit_panel.tau_range("angle_random_walk", "gyro2") == moved
    assert tab.workspace.noise_terms.names == ("gyro1", "gyro2", "gyro3")
    assert "angle random walk" in tab.fit_panel.checks["angle_random_walk"].text()
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        combo.setCurrentIndex(combo.findData("accelerometer"))
    assert tab.fit_panel.mode == "joint"  # the accelerometers' view back too


def test_the_exports_hold_the_accelerometers_in_their_names_and_units(qtbot, imu_tab, tmp_path):
    tab = imu_tab
    show_accelerometers(qtbot, tab)
    tab.export_to(tmp_path / "acc.json")
    tab.export_to(tmp_path / "acc.csv")
    document = json.loads((tmp_path / "acc.json").read_text())
    assert document["gyros"] == [] and [a["name"] for a in document["accelerometers"]] == list(AXES)
    terms = document["accelerometers"][0]["terms"]
    assert terms["velocity_random_walk"]["unit"] == "m/s/h^0.5" and terms["bias_instability"]["unit"] == "mg"
    shown = tab.fit_panel.table.coefficient("acc_x", "angle_random_walk")
    assert terms["velocity_random_walk"]["value"] == pytest.approx(shown.value, rel=1e-12)
    csv_text = (tmp_path / "acc.csv").read_text()
    assert "acc_x" in csv_text and "velocity_random_walk" in csv_text and "gyro1" not in csv_text
    with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
        tab.export_to(tmp_path / "acc.allan.csv")
    curves = (tmp_path / "acc.allan.csv").read_text()
    assert "# accelerometers (acc_x, acc_y, acc_z): value/lo/hi in m/s^2" in curves
    first = next(line for line in curves.splitlines() if line.startswith("acc_x,adev,"))
    assert float(first.split(",")[4]) == pytest.approx(
        tab.analysis.gyros[0].allan.adev[0], rel=1e-9
    )  # 10 digits


def test_kalibr_takes_the_accelerometer_fit_shown_and_says_which_axis(qtbot, imu_tab, tmp_path):
    import yaml
    from dialogs import when_shown

    from vgyro_gui.gui.allan.kalibr_export import AccelerometerDialog

    tab = imu_tab
    show_accelerometers(qtbot, tab)
    tab.fit_panel.set_mode("joint")
    seen = {}

    def edit_one(dialog):
        seen.update(nd=float(dialog.noise_density.text()), note=dialog.note.text())
        dialog.random_walk.setText("5e-4")  # edited: both are written as given
        dialog.buttons.accepted.emit()

    largest = max(g.joint.terms["angle_random_walk"].value for g in tab.analysis.gyros)
    when_shown(AccelerometerDialog, edit_one)
    with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
        tab.export_to(tmp_path / "imu.yaml")  # the shown fit: nothing to analyse first
    assert seen["nd"] == pytest.approx(largest / 60, rel=1e-5)  # VRW / 60, the largest axis
    assert "of accelerometer acc_y (joint fit)" in seen["note"]
    data = yaml.safe_load((tmp_path / "imu.yaml").read_text())
    assert data["accelerometer_random_walk"] == 5e-4
    assert data["accelerometer_noise_density"] == pytest.approx(largest / 60, rel=1e-5)
    gyro_n = max(g.joint.terms["angle_random_walk"].value for g in tab.workspace.analysis.gyros)
    assert data["gyroscope_noise_density"] == pytest.approx(gyro_n * np.pi / 180 / 60, rel=1e-9)


def test_a_session_keeps_the_kind(qtbot, imu_tab):
    tab = imu_tab
    show_accelerometers(qtbot, tab)
    saved = tab.workspace.allan.to_session()
    assert saved["kind"] == "accelerometer" and saved["units"] == "mg" and "acc_x" in saved["regions"]
    assert AllanSettings.from_session({**saved, "kind": "magnetometer"}).kind == "gyro"
    assert AllanSettings.from_session({**saved, "kind": "gyro"}).units == "deg/h"
    with shown_tab(qtbot) as other:
        other.restore_session(saved)
        with qtbot.waitSignal(other.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
            other.set_recording(imu_recording())
        wait_fits(qtbot, other)
        assert [g.name for g in blocker.args[0].gyros] == list(AXES)
        assert other.controls.kind.currentData() == "accelerometer" and other.plot.units == "mg"
        assert other.fit_panel.ranges["acc_y"] == tab.fit_panel.ranges["acc_y"]


def test_following_the_live_recording_analyses_its_accelerometers(qtbot, imu_tab):
    tab = imu_tab
    show_accelerometers(qtbot, tab)
    tab.follow.setChecked(True)
    grown = replace(imu_recording(), path=None)  # the live recording, another object each time
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
        tab.workspace.live.set_recording(grown)
    assert [g.name for g in blocker.args[0].gyros] == list(AXES)
    assert tab.workspace.noise_terms.names == ("gyro1", "gyro2", "gyro3")
