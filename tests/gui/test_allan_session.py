"""The Allan tab's state in sessions (#30): every setting of AllanSettings comes back, the segment
included; a session from before the segment opens with every sample."""

from __future__ import annotations

import json

from allan_helpers import ANALYSIS_TIMEOUT_MS
from test_session import session_state, version_1_session

from vgyro_gui import assets


def _analysed(window, segment: str) -> bool:
    tab = window.allan_tab
    return (
        tab.analysis is not None
        and tab.analysis.settings.segment == segment
        and not tab.runner.running
        and not tab.fit_panel.fitter.running
    )


def test_the_allan_settings_come_back_from_a_session(qtbot, main_window, new_window, tmp_path):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: _analysed(w, "all"), timeout=ANALYSIS_TIMEOUT_MS)
    w.allan_tab.state.set(segment="static", despike=True, units="deg/s", deviation="mdev", taus="log:8")
    qtbot.waitUntil(lambda: _analysed(w, "static"), timeout=ANALYSIS_TIMEOUT_MS)
    path = tmp_path / "static.vgyro"
    assert w.sessions.save(path)
    assert json.loads(path.read_text())["allan"]["segment"] == "static"
    new_window.open_file(str(path))
    qtbot.waitUntil(lambda: _analysed(new_window, "static"), timeout=ANALYSIS_TIMEOUT_MS)
    tab = new_window.allan_tab
    assert tab.state.settings == w.allan_tab.state.settings
    assert tab.controls.segment.currentData() == "static" and tab.deviations.selected == "mdev"
    assert tab.controls.units.currentText() == "deg/s" and tab.controls.despike.isChecked()


def test_a_session_without_the_segment_analyses_every_sample(qtbot, main_window, tmp_path):
    recording = assets.resource_path(assets.SAMPLE_RECORDING)
    main_window.allan_tab.state.set(segment="static")  # a choice of before: the session's stands
    main_window.open_file(str(version_1_session(tmp_path / "old.vgyro", session_state(recording))))
    qtbot.waitUntil(lambda: _analysed(main_window, "all"), timeout=ANALYSIS_TIMEOUT_MS)
    assert main_window.allan_tab.controls.segment.currentData() == "all"
