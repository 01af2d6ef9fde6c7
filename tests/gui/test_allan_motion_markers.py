"""The Allan tab's drift plot: motion stretches shaded with their note and the "static stretches
only" choice (#27), the operator's markers drawn and their stretches usable as the range (#33)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab, wait_fits

from vgyro_gui.io.loader import load_recording, sidecar_path
from vgyro_gui.io.writer import write_recording
from vgyro_gui.workspace.markers import Marker, marker_ranges, markers_of

RATE_HZ = 50.0
#: the turn: 100 deg/s on gyro 2 from 120 s to 130 s of a 300 s static record
TURN_S = (120.0, 130.0)


def _turning(tmp_path, markers=None):
    rng = np.random.default_rng(7)
    t = np.arange(int(300 * RATE_HZ)) / RATE_HZ
    gyros = rng.normal(0.0, 0.05, (t.size, 3))
    gyros[(t >= TURN_S[0]) & (t < TURN_S[1]), 1] += 100.0
    path = tmp_path / "turning.csv"
    sidecar = None if markers is None else {"vgyro_sidecar": 1, "markers": markers}
    write_recording(path, t, gyros, ["gyro1", "gyro2", "gyro3"], rate_hz=RATE_HZ, sidecar=sidecar)
    return load_recording(path)


def test_the_motion_is_shaded_noted_and_left_out_when_asked(qtbot, tmp_path):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, _turning(tmp_path))
        shading = tab.controls.motion_shading.items
        assert len(shading) == 1
        lo, hi = shading[0].getRegion()
        assert abs(lo - TURN_S[0]) < 1.0 and abs(hi - TURN_S[1]) < 1.0
        assert tab.controls.motion_label.isVisible()
        assert "Motion: 1 stretch" in tab.controls.motion_label.text()
        whole_n = tab.analysis.gyros[1].joint.terms["angle_random_walk"].value
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
            tab.controls.segment.setCurrentIndex(tab.controls.segment.findData("static"))
        wait_fits(qtbot, tab)
        static = blocker.args[0]
        assert static.settings.segment == "static" and "left out" in tab.controls.motion_label.text()
        static_n = static.gyros[1].joint.terms["angle_random_walk"].value
        truth = 0.05 * 60 / np.sqrt(RATE_HZ)  # white noise of 0.05 deg/s at 50 Hz, deg/h^0.5
        assert static_n == pytest.approx(truth, rel=0.15)
        assert whole_n is None or whole_n > 2 * truth  # the turn analysed as noise
        assert "static stretches only" in tab.workspace.noise_terms.detail


def test_the_markers_are_drawn_and_bound_the_range(qtbot, tmp_path):
    marks = [{"label": "door", "t": 100.0, "host_t": 100.2, "time": "x"}, {"label": "heater on", "t": 200.0},
             {"label": "bad", "t": "soon"}]  # fmt: skip
    recording = _turning(tmp_path, marks)
    assert markers_of(recording)[0] == (Marker("door", 100.0), Marker("heater on", 200.0))
    assert "1 of 3 markers unreadable" in markers_of(recording)[1]
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, recording)
        lines = tab.controls.marker_lines.items
        assert [line.value() for line in lines] == [100.0, 200.0]
        combo = tab.controls.markers
        assert combo.isVisible() and combo.count() == 3
        assert combo.itemText(1).startswith("door → heater on")
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
            combo.activated.emit(1)
        wait_fits(qtbot, tab)
        assert blocker.args[0].samples == pytest.approx(100 * RATE_HZ, abs=2)
        assert tab.workspace.allan.settings.sample_range == (100.0, 200.0)
        assert "1 of 3 markers unreadable, left out" in tab.status.text()


def test_a_recording_without_markers_hides_the_choice(qtbot, tmp_path):
    recording = _turning(tmp_path)
    assert not sidecar_path(recording.path).exists() and markers_of(recording) == ((), None)
    (tmp_path / "turning.csv.json").write_text(json.dumps({"vgyro_sidecar": 1, "markers": "none"}))
    assert "not a list" in markers_of(load_recording(tmp_path / "turning.csv"))[1]
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, recording)
        assert not tab.controls.markers.isVisible() and tab.controls.marker_lines.items == []


def test_marker_stretches_run_from_the_start_to_the_end():
    ranges = marker_ranges((Marker("a", 5.0), Marker("", 8.0), Marker("out", 20.0)), 0.0, 10.0)
    assert ranges == (("start → a", 0.0, 5.0), ("a → marker 2", 5.0, 8.0), ("marker 2 → end", 8.0, 10.0))
