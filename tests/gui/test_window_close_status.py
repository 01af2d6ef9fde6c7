"""The window's friction: closing during a job says so and returns at once (no freeze while the job
finishes), and the status bar shows the current state, never a message of a finished action."""

from __future__ import annotations

import threading
import time

from PySide6.QtCore import QThreadPool

from vgyro_gui.gui import main_window as main_window_module
from vgyro_gui.workspace.live_state import LiveSource

JOB_S = 3.0  # a job with no progress report for 3 s (a joint fit froze the close that long)


def test_closing_during_a_job_returns_at_once_and_says_so(qtbot, capfd):
    window = main_window_module.MainWindow()
    qtbot.addWidget(window)
    window.show()
    qtbot.waitExposed(window)
    started, done = threading.Event(), threading.Event()

    def slow(progress):
        started.set()
        time.sleep(JOB_S)  # no progress report: cancelling cannot stop it early
        done.set()

    window.analyses._runner.submit(slow)
    assert started.wait(10)
    capfd.readouterr()
    begun = time.monotonic()
    window.close()
    took = time.monotonic() - begun
    assert not window.isVisible() and not done.is_set()
    assert took < 0.5, f"closing took {took:.2f} s"  # it was the job's 3 s
    assert "Closing: 1 computation(s) stopped" in capfd.readouterr().err
    assert QThreadPool.globalInstance().waitForDone(int(2 * JOB_S * 1000)) and done.is_set()


def test_the_status_bar_shows_the_state_and_an_event_only_for_a_while(qtbot, main_window, monkeypatch):
    bar = main_window.statusBar()
    assert bar.currentMessage() == main_window_module.READY_TEXT
    main_window.workspace.live.set_source(LiveSource("/dev/pts/9", "ascii", 100.0))
    assert bar.currentMessage() == "live: /dev/pts/9 (100 Hz)"
    monkeypatch.setattr(main_window_module, "EVENT_MESSAGE_MS", 50)
    main_window.show_event("Reading cancelled")
    assert bar.currentMessage() == "Reading cancelled"
    qtbot.waitUntil(lambda: bar.currentMessage() == "live: /dev/pts/9 (100 Hz)", timeout=2000)
    main_window.workspace.live.set_source(None)  # the source went: its message goes with it
    assert bar.currentMessage() == main_window_module.READY_TEXT
