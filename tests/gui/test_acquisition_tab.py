"""The Acquisition tab, for real: the simulated array on a pseudo-terminal read through pyserial.

Every test ends with every acquisition thread (reader, simulated device, recorder) stopped.
"""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt, QTimer
from PySide6.QtGui import QWheelEvent
from PySide6.QtWidgets import QApplication, QMessageBox
from thread_spy import threads_calling

from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.gui.acquisition import tab as acquisition_module
from vgyro_gui.io.loader import load_recording

THREAD_PREFIXES = ("serial ", "vgyro-sim", "recorder ")


def acquisition_threads() -> list[str]:
    return [t.name for t in threading.enumerate() if t.is_alive() and t.name.startswith(THREAD_PREFIXES)]


@pytest.fixture
def tab(qtbot):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab
    from vgyro_gui.gui.app import make_application

    make_application()
    assert acquisition_threads() == []
    widget = AcquisitionTab()
    widget.resize(1200, 760)
    qtbot.addWidget(widget)
    widget.show()
    qtbot.waitExposed(widget)
    yield widget
    widget.shutdown()
    assert acquisition_threads() == []


def frames_drawn(tab) -> int:
    """Frames of the history up to the newest point every curve reaches (where the curves are
    peak-decimated, a bin's points are at its start: up to a bin's frames fewer)."""
    ends = [curve.getOriginalDataset()[0] for curve in tab.plots.curves]
    newest = min((x[-1] if x is not None and len(x) else -np.inf) for x in ends)
    return int(np.searchsorted(tab.history.t, newest, "right"))


def test_simulated_array_reaches_the_plots_and_disconnects(qtbot, tab):
    tab.window_box.setCurrentText("10 s")  # fewer frames than pixels: each drawn as it is
    assert tab.connect_simulated()
    assert tab.session.device is not None  # the simulated device, read through its pty
    assert tab.session.port == tab.session.device.port
    names = acquisition_threads()
    assert "vgyro-sim" in names and any(name.startswith("serial ") for name in names)
    qtbot.waitUntil(lambda: frames_drawn(tab) >= 50, timeout=10000)
    first = frames_drawn(tab)
    qtbot.waitUntil(lambda: frames_drawn(tab) >= first + 30, timeout=10000)  # still growing
    t, y = tab.plots.curves[0].getOriginalDataset()
    assert np.all(np.diff(t) >= 0) and np.all(np.isfinite(y))  # in time order (a bin: min, max at one t)
    assert tab.status_panel.state == "connected"
    assert tab.source_panel.connect_button.text() == "Disconnect"
    qtbot.waitUntil(lambda: tab.status_panel.counter_labels["frames"].text() not in ("-", "0"), timeout=5000)
    qtbot.waitUntil(lambda: "frames)" in tab.status_panel.window_label.text(), timeout=5000)
    span_s = float(tab.status_panel.window_label.text().split()[2])  # "over the 1.3 s shown (131 frames)"
    # the frames' time, not the axis', to the label's 0.1 s (0.79 s is shown as 0.8)
    assert 0 < span_s <= float(f"{tab.history.t[-1] - tab.history.t[0]:.1f}") < 10

    session = tab.session
    tab.disconnect_source()
    assert tab.session is None and acquisition_threads() == []
    assert tab.status_panel.state == "disconnected"
    assert tab.source_panel.connect_button.text() == "Connect"
    stats = session.stats()
    assert stats.dropped == 0 and stats.parse_errors == 0
    assert frames_drawn(tab) == stats.frames  # everything read was drawn, and the data stays


def test_a_bad_port_gives_the_error_and_starts_nothing(qtbot, tab, tmp_path):
    bad = str(tmp_path / "ttyNOPE0")
    with qtbot.waitSignal(tab.error, timeout=5000) as blocker:
        assert not tab.connect_port(bad)
    assert bad in blocker.args[0] and "Traceback" not in blocker.args[0]
    assert tab.session is None and acquisition_threads() == []
    assert tab.status_panel.state == "disconnected"
    assert tab.source_panel.connect_button.text() == "Connect"


def test_record_from_connect_keeps_every_frame_and_the_markers(qtbot, tab, tmp_path):
    path = tmp_path / "run.csv"
    assert tab.start_recording(path)  # armed: starts with the first frame
    assert not path.exists()
    assert tab.connect_simulated()
    session = tab.session
    # the recorder's own count (the history is filled before the recorder gets the same block)
    qtbot.waitUntil(lambda: session.recorder.frames >= 120, timeout=10000)
    tab.add_marker("door opened")
    qtbot.waitUntil(lambda: len(tab.history) >= 220, timeout=10000)
    tab.activateWindow()
    tab.plots.setFocus()
    qtbot.waitUntil(tab.plots.hasFocus, timeout=5000)
    qtbot.keyClick(tab.plots, Qt.Key_M)  # the operator's hotkey
    qtbot.waitUntil(lambda: session.recorder.frames >= 250, timeout=10000)
    qtbot.waitUntil(lambda: "frames" in tab.record_panel.info_label.text(), timeout=5000)
    tab.disconnect_source()

    recording = load_recording(path)
    stats = session.stats()
    assert recording.samples == stats.frames == session.recorded_frames
    assert stats.dropped == 0
    assert np.all(np.diff(recording.t) > 0)
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["complete"] is True
    assert meta["counters"]["frames"] == stats.frames
    assert [m["label"] for m in meta["markers"]] == ["door opened", "M2"]
    assert 1.0 <= meta["markers"][0]["t"] < meta["markers"][1]["t"] <= recording.t[-1]
    assert [label for _, label in tab.plots.markers] == ["door opened", "M2"]
    assert len(tab.plots.marker_lines()) == 2


def test_record_while_streaming_then_analyse_the_file(qtbot, tab, tmp_path):
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: len(tab.history) >= 50, timeout=10000)
    path = tmp_path / "later.csv"
    assert tab.start_recording(path)
    session = tab.session
    qtbot.waitUntil(lambda: session.recorder is not None and session.recorder.frames >= 100, timeout=10000)
    tab.stop_recording()
    assert session.recorder is None and tab.session is session  # acquisition goes on
    assert load_recording(path).samples == session.recorded_frames
    with qtbot.waitSignal(tab.analyse_requested, timeout=10000) as blocker:
        tab.analyse()
    assert blocker.args[0].path == path and blocker.args[0].samples == session.recorded_frames
    # the next recording gets a new automatic name: the first file is never replaced
    assert tab.record_panel.target() != path


def test_analyse_without_recording_uses_the_buffer(qtbot, tab):
    with qtbot.waitSignal(tab.error, timeout=2000):
        tab.analyse()  # nothing yet: an error, not a traceback
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: len(tab.history) >= 150, timeout=10000)
    with qtbot.waitSignal(tab.analyse_requested, timeout=5000) as blocker:
        tab.analyse()
    recording = blocker.args[0]
    assert recording.path is None and recording.samples >= 150 and recording.n_gyros == 3
    assert recording.rate_hz == 100.0 and recording.gaps == ()


def test_an_existing_file_is_not_replaced_without_asking(qtbot, tab, tmp_path):
    path = tmp_path / "precious.csv"
    path.write_text("keep me\n")
    assert tab.connect_simulated()

    def answer_no() -> None:
        box = QApplication.activeModalWidget()
        assert isinstance(box, QMessageBox) and "precious.csv" in box.text()
        box.button(QMessageBox.No).click()

    QTimer.singleShot(0, answer_no)
    assert not tab.start_recording(path)
    assert path.read_text() == "keep me\n" and tab.session.recorder is None


def test_an_unwritable_file_gives_the_error_and_acquisition_goes_on(qtbot, tab, tmp_path):
    assert tab.connect_simulated()
    with qtbot.waitSignal(tab.error, timeout=5000) as blocker:
        assert not tab.start_recording(tmp_path / "no_such_folder" / "x.csv")
    assert "x.csv" in blocker.args[0]
    before = len(tab.history)
    qtbot.waitUntil(lambda: len(tab.history) > before + 20, timeout=10000)


def test_reconnecting_state_is_shown_and_counted(qtbot, tab):
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: len(tab.history) >= 20, timeout=10000)
    tab.session.device.disconnect()
    qtbot.waitUntil(lambda: tab.status_panel.state == "reconnecting", timeout=10000)
    assert tab.status_panel.badge.text().startswith("RECONNECTING")
    tab.session.device.reconnect()
    qtbot.waitUntil(lambda: tab.status_panel.state == "connected", timeout=10000)
    qtbot.waitUntil(lambda: tab.status_panel.counter_labels["reconnects"].text() == "1", timeout=5000)
    before = len(tab.history)
    qtbot.waitUntil(lambda: len(tab.history) > before + 20, timeout=10000)


def test_freeze_zoom_follow_and_clear(qtbot, tab):
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: frames_drawn(tab) >= 60, timeout=10000)
    tab.freeze_button.setChecked(True)
    frozen = frames_drawn(tab)
    qtbot.waitUntil(lambda: len(tab.history) >= frozen + 30, timeout=10000)
    assert frames_drawn(tab) == frozen  # the view holds, the data keeps coming
    tab.freeze_button.setChecked(False)
    qtbot.waitUntil(lambda: frames_drawn(tab) >= frozen + 30, timeout=5000)

    viewport = tab.plots.viewport()
    centre = QPointF(viewport.width() / 2, viewport.height() / 4)
    wheel = QWheelEvent(
        centre, viewport.mapToGlobal(centre), QPoint(0, 0), QPoint(0, 240),
        Qt.NoButton, Qt.NoModifier, Qt.NoScrollPhase, False,
    )  # fmt: skip
    QApplication.sendEvent(viewport, wheel)
    assert not tab.plots.following and tab.follow_button.isEnabled()
    zoomed = tab.plots.visible_range()
    held = len(tab.history)
    qtbot.waitUntil(lambda: len(tab.history) >= held + 30, timeout=10000)
    assert tab.plots.visible_range() == zoomed  # the operator's view stays while streaming
    x, _ = tab.plots.curves[0].getOriginalDataset()
    assert x[0] <= max(zoomed[0], tab.history.t[0]) and x[-1] >= min(zoomed[1], tab.history.t[-1])
    tab.follow_button.click()
    assert tab.plots.following and not tab.follow_button.isEnabled()
    first = float(tab.history.t[0])  # still in the first window: from the first frame on
    assert tab.plots.visible_range() == (first, first + tab.plots.window_s)

    tab.clear_view()
    assert len(tab.history) < 10
    qtbot.waitUntil(lambda: 10 <= frames_drawn(tab), timeout=5000)
    assert tab.session.ring.total_written > frames_drawn(tab) + 50  # the buffer keeps everything


def test_new_frames_and_live_recordings_reach_the_workspace(qtbot, tab, monkeypatch):
    monkeypatch.setattr(acquisition_module, "LIVE_RECORDING_INTERVAL_S", 1.0)
    blocks = []
    tab.workspace.live.frames.connect(lambda t, rates, rate_hz: blocks.append((t, rates, rate_hz)))
    live = []
    tab.workspace.live.recording_changed.connect(live.append)
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: len(live) >= 1 and sum(len(b[0]) for b in blocks) >= 150, timeout=10000)
    t = np.concatenate([b[0] for b in blocks])
    rates = np.concatenate([b[1] for b in blocks])
    assert rates.shape == (len(t), 3) and {b[2] for b in blocks} == {100.0}
    assert np.all(np.diff(t) > 0)  # each frame once, in order
    assert np.allclose(np.diff(t), 0.01)
    assert live[0].samples >= acquisition_module.MIN_LIVE_SAMPLES and live[0].path is None


def test_the_live_recording_is_copied_from_the_ring_off_the_gui_thread(qtbot, tab, monkeypatch):
    """At 1 kHz x 24 the ring's copy is 78 MB (40-300 ms with its gap search): never on the thread
    that draws; a copy finished after its session has gone is not handed over."""
    from vgyro_gui.acquisition.live_session import LiveSession

    monkeypatch.setattr(acquisition_module, "LIVE_RECORDING_INTERVAL_S", 0.5)
    copied_on = threads_calling(monkeypatch, LiveSession, "recording_from_ring")
    live = []
    tab.workspace.live.recording_changed.connect(live.append)
    tab._pacer.interval_s = 0.5
    assert tab.connect_simulated()
    qtbot.waitUntil(lambda: len(live) >= 1, timeout=10000)
    assert copied_on and threading.main_thread() not in copied_on
    assert live[0].samples >= acquisition_module.MIN_LIVE_SAMPLES
    session = tab.session
    tab.disconnect_source()
    tab._hand_over((session, live[0]))  # a copy of the session just disconnected, arriving late
    assert len(live) == 1


def test_a_full_disk_gives_the_error_and_acquisition_goes_on(qtbot, tab, full_filesystem):
    full = full_filesystem / "full.csv"  # every write there fails with ENOSPC
    assert tab.connect_simulated()
    tab.record_panel.set_target(full, replace_ok=True)
    with qtbot.waitSignal(tab.error, timeout=5000) as blocker:
        assert not tab.start_recording()
    assert "full.csv" in blocker.args[0] and "space" in blocker.args[0]
    assert tab.session.recorder is None
    before = len(tab.history)
    qtbot.waitUntil(lambda: len(tab.history) > before + 20, timeout=10000)
