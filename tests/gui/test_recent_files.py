"""File > Open recent: a file that failed to open leaves the list (the dialog still says why)."""

from __future__ import annotations

from pathlib import Path

from vgyro_gui import assets


def test_a_file_that_fails_to_open_leaves_the_recent_files(qtbot, main_window, tmp_path):
    good = str(assets.resource_path(assets.SAMPLE_RECORDING))
    main_window.open_file(good)
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,gyro1\n0.00,0.1\n0.01,abc\n")
    main_window.open_file(str(bad))
    assert str(bad.resolve()) in main_window.recent_files()  # listed while it is read
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    assert "bad.csv" in main_window.error_dialog.text()
    assert main_window.recent_files() == [str(Path(good).resolve())]
    menu_paths = [a.text() for a in main_window.recent_menu.actions()]
    assert menu_paths == main_window.recent_files()
    main_window.error_dialog.accept()


def test_a_recent_file_that_has_gone_is_dropped_when_chosen(qtbot, main_window, tmp_path):
    gone = tmp_path / "gone.csv"
    gone.write_text("t,gyro1\n0.00,0.1\n0.01,0.2\n")
    main_window._add_recent(str(gone))
    gone.unlink()
    main_window.recent_menu.actions()[0].trigger()
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    assert "gone.csv" in main_window.error_dialog.text()
    assert main_window.recent_files() == []
    assert not main_window.recent_menu.isEnabled()
    main_window.error_dialog.accept()


def test_a_broken_session_leaves_the_recent_files(qtbot, main_window, tmp_path):
    session = tmp_path / "broken.vgyro"
    session.write_text("{not json")
    main_window.open_file(str(session))
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    assert main_window.recent_files() == []
    main_window.error_dialog.accept()
