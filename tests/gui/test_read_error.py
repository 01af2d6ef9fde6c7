"""A recording refused on bad rows: the error dialog offers to skip them, the file opens without them
and the Allan tab's notes list them; a re-read in other units keeps skipping them. The status bar's
"Session saved" is an event that goes when the state shows again."""

from __future__ import annotations

import json

import numpy as np
from allan_helpers import ANALYSIS_TIMEOUT_MS
from PySide6.QtWidgets import QMessageBox

from vgyro_gui.gui import main_window as main_window_module
from vgyro_gui.gui.read_error import SKIP_TEXT, offers_skip

ROWS = 3000  # 30 s at 100 Hz: a quick analysis


def _with_bad_rows(path):
    """A 3-gyro recording whose lines 501 (a word) and 901 (a NaN) are bad."""
    rng = np.random.default_rng(7)
    t = np.arange(ROWS) / 100.0
    lines = ["t,gyro1,gyro2,gyro3"] + [
        f"{ti:.2f},{a:.6f},{b:.6f},{c:.6f}" for ti, (a, b, c) in zip(t, rng.normal(0, 0.02, (ROWS, 3)))
    ]
    lines[500] = "4.99,abc,0.1,0.2"
    lines[900] = "8.99,nan,0.1,0.2"
    path.write_text("\n".join(lines) + "\n")
    return path


def _skip_button(dialog):
    return next((b for b in dialog.buttons() if b.text() == SKIP_TEXT), None)


def test_skip_bad_rows_from_the_error_dialog_opens_the_file_and_lists_them(qtbot, main_window, tmp_path):
    path = _with_bad_rows(tmp_path / "bad.csv")
    main_window.open_file(str(path))
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    dialog = main_window.error_dialog
    assert "line 501" in dialog.text() and main_window.recording is None
    button = _skip_button(dialog)
    assert button is not None and "notes" in button.toolTip()
    button.click()
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=ANALYSIS_TIMEOUT_MS)
    recording = main_window.recording
    assert recording.samples == ROWS - 2  # the two bad rows, and only them
    status = main_window.allan_tab.status.text()
    assert "2 bad rows skipped" in status and "line 501" in status and "line 901" in status
    assert str(path.resolve()) in main_window.recent_files()  # it opened: it is a recent file again

    # "File holds" rad/s reads the file again: its bad rows are skipped again, not refused
    main_window.error_dialog = None
    main_window.reinterpret_file("rad/s", "rate")
    qtbot.waitUntil(lambda: main_window.recording is not recording, timeout=10000)
    assert main_window.recording.units == "rad/s" and main_window.recording.samples == ROWS - 2
    assert main_window.error_dialog is None


def test_a_session_of_a_file_opened_skipping_its_bad_rows_opens_so_again(qtbot, main_window, tmp_path):
    path = _with_bad_rows(tmp_path / "bad.csv")
    main_window.open_file(str(path), skip_bad_rows=True)
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=ANALYSIS_TIMEOUT_MS)
    session = tmp_path / "bad.vgyro"
    assert main_window.sessions.save(session)
    assert json.loads(session.read_text())["recording"]["skip_bad_rows"] is True
    main_window.open_file(str(session))
    qtbot.waitSignal(main_window.sessions.restored, timeout=10000).wait()
    assert main_window.error_dialog is None and main_window.recording.samples == ROWS - 2
    assert main_window.read_skipping_bad_rows()  # saved again, it says so again


def test_a_file_still_refused_with_skipping_gets_no_second_offer(qtbot, main_window, tmp_path):
    path = tmp_path / "unnamed.csv"
    path.write_text("t,,gyro2\n0.00,0.1,0.2\n0.01,0.1,0.2\n")  # a header column without a name
    main_window.open_file(str(path))
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    first = main_window.error_dialog
    assert "line 1" in first.text()
    _skip_button(first).click()  # skipping rows cannot cure a header
    qtbot.waitUntil(lambda: main_window.error_dialog is not first, timeout=10000)
    assert _skip_button(main_window.error_dialog) is None and main_window.recording is None


def test_the_offer_is_for_text_recordings_whose_error_names_a_line(tmp_path):
    assert offers_skip(tmp_path / "a.csv", f"{tmp_path}/a.csv line 12, column 'gyro1': 'x' is not a number")
    assert not offers_skip(tmp_path / "a.csv", f"{tmp_path}/a.csv: no such file")
    assert not offers_skip(tmp_path / "a.npz", "a.npz line 3: not a thing an npz says")
    assert not offers_skip(tmp_path / "a.bag", "a.bag line 3: nor a bag")


def test_session_saved_is_an_event_the_state_replaces(qtbot, main_window, tmp_path, monkeypatch):
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=ANALYSIS_TIMEOUT_MS)
    monkeypatch.setattr(main_window_module, "EVENT_MESSAGE_MS", 100)
    bar = main_window.statusBar()
    assert main_window.sessions.save(tmp_path / "s.vgyro")
    assert bar.currentMessage().startswith("Session saved to")
    qtbot.waitUntil(lambda: bar.currentMessage() == main_window.state_text(), timeout=3000)
    assert "sample_recording.csv" in bar.currentMessage()
    # the dialog's button is AcceptRole: an error without an action keeps only OK
    main_window.show_error("plain")
    assert [b.text() for b in main_window.error_dialog.buttons()] == ["OK"]
    assert main_window.error_dialog.icon() == QMessageBox.Critical
