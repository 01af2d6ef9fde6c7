"""The Allan tab as a view of the workspace's AllanState (#30): edits reach the state, the state's
changes reach the widgets and the analysis, a new recording resets its part, follow live goes through
the workspace's LiveState, and the choices of older sessions open."""

from __future__ import annotations

from dataclasses import replace

import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab, wait_fits

from vgyro_gui.workspace.allan_state import SETTINGS, AllanSettings


@pytest.fixture
def loaded(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        yield tab


def test_each_setting_is_declared_once_and_its_session_form_round_trips():
    s = AllanSettings(taus="log:20", detrend_order=2, rate_hz=50.0, units="deg/s", sample_range=(1.0, 9.0),
                      despike=True, segment="static", deviation="mdev")  # fmt: skip
    session = s.to_session()
    assert tuple(session) == SETTINGS and session["sample_range"] == {"t_start_s": 1.0, "t_stop_s": 9.0}
    assert AllanSettings.from_session(session) == s
    older = {k: v for k, v in session.items() if k not in ("segment", "deviation", "despike")}
    assert AllanSettings.from_session(older) == replace(s, segment="all", deviation="adev", despike=False)
    assert AllanSettings.from_session({**session, "segment": "longest-ever"}).segment == "all"


def test_a_widget_edit_is_written_into_the_state_and_a_state_change_is_shown_and_analysed(qtbot, loaded):
    state = loaded.workspace.allan
    loaded.controls.despike.setChecked(True)
    assert state.settings.despike is True
    loaded.controls.segment.setCurrentIndex(loaded.controls.segment.findData("static"))
    assert state.settings.segment == "static"
    with qtbot.waitSignal(loaded.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS) as blocker:
        state.set(rate_hz=50.0, detrend_order=1, taus="decade")
    wait_fits(qtbot, loaded)
    analysis = blocker.args[0]
    assert analysis.rate_hz == 50.0 and analysis.settings.detrend_order == 1
    assert analysis.settings.taus == "decade" and analysis.settings.segment == "static"
    c = loaded.controls
    assert c.rate.value() == 50.0 and c.detrend.currentData() == 1 and c.grid.currentData() == "decade"
    assert c.despike.isChecked()
    state.set(units="deg/s")
    assert c.units.currentText() == "deg/s" and loaded.plot.units == "deg/s"


def test_a_new_recording_resets_the_range_and_rate_but_keeps_the_choices(qtbot, loaded):
    state = loaded.workspace.allan
    with qtbot.waitSignal(loaded.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        loaded.controls.set_sample_range(30.0, 89.995)
    wait_fits(qtbot, loaded)
    state.set(rate_hz=80.0, despike=True)
    assert state.settings.sample_range == pytest.approx((30.0, 89.995))
    recording = sample_recording()
    short = replace(recording, t=recording.t[:9000], gyros=recording.gyros[:9000])
    analyse(qtbot, loaded, short)
    assert state.settings.sample_range is None and state.settings.rate_hz == recording.rate_hz
    assert state.settings.despike is True
    assert loaded.analysis.samples == 9000 and loaded.controls.range_label.text().startswith("whole record")


def test_follow_live_reads_the_workspace_live_recording(qtbot):
    with shown_tab(qtbot) as tab:
        live = tab.workspace.live
        live.set_recording(sample_recording())
        assert tab.analysis is None  # not followed
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.follow.setChecked(True)  # the stream so far, at once
        assert tab.workspace.allan.follow_live and tab.recording is sample_recording()
        wait_fits(qtbot, tab)
