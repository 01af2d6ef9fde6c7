"""Sessions in the main window: save, open in a new window, same regions, table and fusion; errors; CLI."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS
from bags import simulated_imu, write_ros2_bag
from fusion_helpers import RUN_TIMEOUT_MS
from PySide6.QtGui import QImage, QKeySequence
from PySide6.QtWidgets import QMessageBox

from vgyro_gui import assets
from vgyro_gui.core.noise.terms import TERMS

N = "angle_random_walk"
B = "bias_instability"


def settled(window) -> bool:
    """Allan analysis and fits done, and the last fusion run used exactly the parameters shown."""
    allan, fusion = window.allan_tab, window.fusion_tab
    return (
        allan.analysis is not None
        and not allan.runner.running
        and not allan.fit_panel.fitter.running
        and fusion.last_run is not None
        and fusion.status.text().startswith("Done.")
        and fusion.last_run.terms == fusion.state.terms
    )


def table_cells(window) -> dict:
    panel = window.allan_tab.fit_panel
    names = [g.name for g in window.allan_tab.analysis.gyros]
    return {(g, t): (panel.table.text(g, t), panel.table.coefficient(g, t)) for g in names for t in TERMS}


def test_a_session_reopens_in_a_new_window_as_it_was_saved(qtbot, main_window, new_window, tmp_path):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    panel = w.allan_tab.fit_panel
    # on gyro2 (not the gyro shown first): a short-tau N range, and B switched off
    panel.set_active_gyro("gyro2")
    with qtbot.waitSignal(w.allan_tab.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.regions[N].setRegion((math.log10(0.05), math.log10(2.0)))
    if not panel.checks[B].isChecked():  # seeded off where B does not dominate the joint model
        with qtbot.waitSignal(w.allan_tab.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
            panel.checks[B].setChecked(True)
    with qtbot.waitSignal(w.allan_tab.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
        panel.checks[B].setChecked(False)
    # the fusion parameters: a warm-up of 20 % and gyro1's N typed over, then run with them
    params = w.fusion_tab.params
    params.warmup.setValue(20)
    params.terms_table.item(0, 0).setText("0.5")
    with qtbot.waitSignal(w.fusion_tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        w.fusion_tab.run()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    saved_range = panel.tau_range(N, "gyro2")
    assert saved_range.tau_min == pytest.approx(0.05) and saved_range.tau_max == pytest.approx(2.0)
    cells = table_cells(w)
    assert cells[("gyro2", B)][1] is None  # unticked: nothing fitted

    path = tmp_path / "bench.vgyro"
    assert w.sessions.save(path)
    assert str(path) in w.statusBar().currentMessage()

    new_window.open_file(str(path))
    qtbot.waitUntil(lambda: settled(new_window), timeout=RUN_TIMEOUT_MS)
    panel2 = new_window.allan_tab.fit_panel
    assert panel2.tau_range(N, "gyro2") == saved_range  # exact: floats survive the JSON round trip
    assert panel2.session_state() == panel.session_state()  # every gyro's ranges, boxes, mode, gyro shown
    assert panel2.active_gyro == "gyro2" and not panel2.checks[B].isChecked()
    lo, hi = panel2.regions[N].getRegion()
    assert (10**lo, 10**hi) == pytest.approx((0.05, 2.0), rel=1e-12)  # the region drawn where it was
    assert table_cells(new_window) == cells  # same text and same Coefficient in every cell

    params2 = new_window.fusion_tab.params
    assert params2.warmup.value() == 20
    used = new_window.fusion_tab.last_run
    assert used.terms[0].N_deg_rh == 0.5 and used.terms[0].sources["N"] == "edited"
    assert used.terms == w.fusion_tab.last_run.terms
    assert used.ratio == pytest.approx(w.fusion_tab.last_run.ratio, rel=1e-9)

    # the results record holds what the first window showed
    document = json.loads(path.read_text())
    record = document["results"]["allan"]
    assert record["terms_source"] == "range fits"  # the workspace's terms, as the fusion used them
    assert cells[("gyro2", N)][0] == record["coefficients"]["gyro2"][N]["text"] + " ⚠"  # cell: + its warning
    assert document["results"]["fusion"]["ratio"] == pytest.approx(w.fusion_tab.last_run.ratio)
    assert document["recording"]["path"] == str(assets.resource_path(assets.SAMPLE_RECORDING).resolve())
    assert "bench.vgyro" in new_window.windowTitle()


def test_controls_joint_mode_and_fusion_edits_come_back(qtbot, main_window, new_window, tmp_path):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    controls = w.allan_tab.controls
    controls.set_detrend(1)
    controls.set_grid("log", 8)
    controls.units.setCurrentText("deg/s")
    controls.set_sample_range(20.0, 150.0)
    qtbot.waitUntil(
        lambda: w.allan_tab.analysis.settings.taus == "log:8" and w.allan_tab.analysis.samples < 14_000,
        timeout=ANALYSIS_TIMEOUT_MS,
    )
    w.allan_tab.fit_panel.set_mode("joint")
    params = w.fusion_tab.params
    params.rho_table.item(0, 1).setText("0.3")
    params.omega_default.setChecked(False)
    params.omega_edit.setText("0.002")
    params.samples_custom.setValue(9_000)
    params.samples_preset.setCurrentText("Custom")
    params.arma_p.setValue(1)
    with qtbot.waitSignal(w.fusion_tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        w.fusion_tab.run()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    first = w.fusion_tab.last_run
    assert first.samples == 9_000 and first.correlation[0, 1] == 0.3 and first.omega_std == 0.002
    path = tmp_path / "joint.vgyro"
    assert w.sessions.save(path)

    new_window.open_file(str(path))
    qtbot.waitUntil(lambda: settled(new_window), timeout=RUN_TIMEOUT_MS)
    assert new_window.allan_tab.controls.session_state() == controls.session_state()
    assert new_window.allan_tab.controls.sample_range() == (20.0, 150.0)
    assert new_window.allan_tab.plot.units == "deg/s"
    assert new_window.allan_tab.fit_panel.mode == "joint"
    assert new_window.allan_tab.analysis.samples == w.allan_tab.analysis.samples
    assert table_cells(new_window) == table_cells(w)
    assert new_window.fusion_tab.session_state() == w.fusion_tab.session_state()
    again = new_window.fusion_tab.last_run
    assert (again.samples, again.correlation[0, 1], again.omega_std, again.arma.order) == (
        9_000,
        0.3,
        0.002,
        (1, 1),
    )
    assert again.ratio == pytest.approx(first.ratio, rel=1e-9)


def test_a_broken_session_gives_a_one_line_error_dialog(qtbot, main_window, tmp_path):
    bad = tmp_path / "broken.vgyro"
    bad.write_text('{"vgyro_session": 1, "allan": ')
    main_window.open_file(str(bad))
    dialog = main_window.error_dialog
    assert dialog is not None and dialog.isVisible() and dialog.icon() == QMessageBox.Critical
    text = dialog.text()
    assert "broken.vgyro line 1" in text and "not JSON" in text and "\n" not in text
    assert main_window.recording is None
    dialog.accept()


def test_save_session_is_ctrl_s_and_needs_a_recording(main_window, tmp_path):
    assert main_window.save_session_action.shortcut() == QKeySequence(QKeySequence.Save)
    assert QKeySequence(QKeySequence.Save).toString() == "Ctrl+S"
    assert not main_window.sessions.save(tmp_path / "empty.vgyro")
    assert "open a recording file first" in main_window.error_dialog.text()
    assert not (tmp_path / "empty.vgyro").exists()


def test_a_session_whose_recording_is_gone_names_the_path_tried(qtbot, main_window, tmp_path):
    recording = shutil.copy(assets.resource_path(assets.SAMPLE_RECORDING), tmp_path / "run.csv")
    path = version_1_session(tmp_path / "run.vgyro", session_state(recording))
    (tmp_path / "run.csv").unlink()
    main_window.open_file(str(path))
    text = main_window.error_dialog.text()
    assert "recording it names is missing" in text and str(tmp_path / "run.csv") in text
    assert "\n" not in text


def version_1_session(path: Path, state: dict) -> Path:
    """``state`` written as vgyro wrote sessions before the workspace's per-tab states (version 1:
    no ``despike``, ``deviation`` or ``bandwidth_hz``): such files still open."""
    document = {"vgyro_session": 1, "vgyro_version": "0.1.0", "saved": "2026-01-01T00:00:00+00:00", **state}
    document["recording"] = {"path": str(Path(state["recording"]["path"]).resolve()), "relative_path": None}
    path.write_text(json.dumps(document, indent=1) + "\n")
    return path


def session_state(recording) -> dict:
    """A version 1 session as the GUI wrote it: gyro1's N range moved, 20 % warm-up, nothing edited."""
    return {
        "recording": {"path": str(recording)},
        "allan": {
            "taus": "octave",
            "detrend_order": None,
            "rate_hz": 100.0,
            "units": "deg/h",
            "sample_range": None,
            "mode": "range",
            "active_gyro": "gyro1",
            "regions": {"gyro1": {N: {"tau_min": 0.05, "tau_max": 2.0, "enabled": True}}},
        },
        "fusion": {
            "terms": [],
            "correlation": None,
            "omega_std": None,
            "arma_selection": "fixed",
            "arma_p": 2,
            "arma_q": 1,
            "arma_method": "ls",
            "samples": None,
            "warmup_percent": 20,
            "detrend_order": 3,
            "quantization_in_r": True,
            "dynamic": True,
        },
        "results": {},
    }


def test_vgyro_gui_opens_a_session_from_the_command_line(tmp_path):
    recording = shutil.copy(assets.resource_path(assets.SAMPLE_RECORDING), tmp_path / "run.csv")
    path = version_1_session(tmp_path / "run.vgyro", session_state(recording))
    png = tmp_path / "shot.png"
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "gui", str(path), "--quit-after", "5", "--screenshot", str(png)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr
    image = QImage(str(png))
    assert image.width() >= 1000 and image.height() >= 650


def test_a_session_on_a_ros_bag_keeps_its_topic_bandwidth_and_deviation(
    qtbot, main_window, new_window, tmp_path
):
    imu = simulated_imu(4000, 100.0, seed=7)
    bag = write_ros2_bag(tmp_path / "bench_bag", {"/imu/left": imu, "/imu/right": imu})
    w = main_window
    w.open_file(str(bag), topic=["/imu/right"])
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    w.allan_tab.deviations.select("mdev")
    w.fusion_tab.params.bandwidth.set_value(5.0)
    with qtbot.waitSignal(w.fusion_tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        w.fusion_tab.run()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    assert w.fusion_tab.last_run.vg1_bandwidth_hz == pytest.approx(5.0, rel=0.05)
    path = tmp_path / "bag.vgyro"
    assert w.sessions.save(path)
    recording = json.loads(path.read_text())["recording"]
    assert recording["topics"] == ["/imu/right"] and "units" not in recording  # a bag is read as a bag

    new_window.open_file(str(path))
    qtbot.waitUntil(lambda: settled(new_window), timeout=RUN_TIMEOUT_MS)
    assert "rostopic: /imu/right" in new_window.recording.comments
    assert new_window.recording.n_gyros == 3  # the one topic saved, not both
    assert new_window.allan_tab.deviations.selected == "mdev"
    assert new_window.fusion_tab.params.bandwidth.value() == 5.0
    assert new_window.fusion_tab.last_run.vg1_bandwidth_hz == pytest.approx(
        w.fusion_tab.last_run.vg1_bandwidth_hz, rel=1e-9
    )
