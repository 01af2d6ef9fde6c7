"""The main window: opening files (good, bad, dropped, recent), tabs, and the command-line hooks."""

from __future__ import annotations

import subprocess
import sys

from PySide6.QtCore import QMimeData, QPointF, Qt, QUrl
from PySide6.QtGui import QDropEvent, QImage
from PySide6.QtWidgets import QMessageBox
from thread_spy import threads_calling

from vgyro_gui import assets
from vgyro_gui.gui.main_window import TAB_TITLES
from vgyro_gui.io.loader import load_recording


def test_three_tabs_in_order(main_window):
    titles = [main_window.tabs.tabText(i) for i in range(main_window.tabs.count())]
    assert titles == list(TAB_TITLES.values()) == ["Acquisition", "Allan", "Fusion"]
    main_window.show_tab("fusion")
    assert main_window.current_tab() is main_window.fusion_tab


def test_opening_the_sample_hands_it_to_the_tabs(qtbot, main_window):
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    assert main_window.recording.n_gyros == 3
    assert main_window.recording.rate_hz == 100.0
    assert "samples" in main_window.statusBar().currentMessage()


def test_a_recordings_spikes_are_found_in_the_loading_worker_not_on_the_gui_thread(
    qtbot, main_window, monkeypatch
):
    import threading

    from vgyro_gui.core import gridded

    threads = threads_calling(monkeypatch, gridded, "find_spikes")
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.recording is not None and main_window.workspace.analysis is not None,
                    timeout=30000)  # fmt: skip
    assert len(threads) == 1 and threads[0] is not threading.main_thread()  # once, for every view


def test_a_bad_file_gives_a_dialog_with_the_data_error(qtbot, main_window, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,gyro1\n0.00,0.1\n0.01,abc\n")
    main_window.open_file(str(bad))
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    dialog = main_window.error_dialog
    assert dialog.isVisible()
    assert dialog.icon() == QMessageBox.Critical
    text = dialog.text()
    assert "bad.csv" in text and "line 3" in text and "Traceback" not in text
    assert main_window.recording is None
    dialog.accept()


def test_a_missing_file_gives_a_dialog_too(qtbot, main_window, tmp_path):
    main_window.open_file(str(tmp_path / "nowhere.csv"))
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=10000)
    assert "nowhere.csv" in main_window.error_dialog.text()


def test_dropping_a_recording_opens_it_and_remembers_it(qtbot, main_window):
    sample = str(assets.resource_path(assets.SAMPLE_RECORDING))
    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(sample)])
    event = QDropEvent(QPointF(10, 10), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    main_window.dropEvent(event)
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    assert main_window.recent_files()[0].endswith("sample_recording.csv")
    assert main_window.recent_menu.actions()[0].text().endswith("sample_recording.csv")


def test_cli_screenshot_and_quit_after(tmp_path):
    png = tmp_path / "shot.png"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "vgyro_gui",
            "gui",
            "--tab",
            "allan",
            "--screenshot",
            str(png),
            "--quit-after",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    image = QImage(str(png))
    assert image.width() >= 1000 and image.height() >= 650


def test_live_stream_reaches_the_allan_and_fusion_tabs(qtbot, main_window):
    """--demo wiring: the simulated array feeds live fusion and the Allan tab's live view."""
    main_window.apply_startup(file=None, port=None, demo=True, tab="fusion")
    fusion, allan, acquisition = main_window.fusion_tab, main_window.allan_tab, main_window.acquisition_tab
    # the sample is fused automatically on load; live fusion uses that run's models
    qtbot.waitUntil(lambda: fusion.last_run is not None, timeout=60000)
    fusion.live_toggle.setChecked(True)
    qtbot.waitUntil(lambda: fusion.live.samples_fused > 200, timeout=30000)
    allan.follow.setChecked(True)
    analysed = []
    allan.noise_terms_changed.connect(lambda payload: analysed.append(allan.recording))
    qtbot.waitUntil(lambda: any(r is not None and r.path is None for r in analysed), timeout=30000)
    assert acquisition.session is not None
    acquisition.disconnect_source()
    assert acquisition.session is None


def test_analyse_this_recording_switches_to_the_allan_tab(qtbot, main_window):
    recording = load_recording(assets.resource_path(assets.SAMPLE_RECORDING))
    main_window.tabs.setCurrentIndex(0)
    main_window.acquisition_tab.analyse_requested.emit(recording)
    assert main_window.tabs.tabText(main_window.tabs.currentIndex()) == TAB_TITLES["allan"]
    assert main_window.workspace.recording is recording
