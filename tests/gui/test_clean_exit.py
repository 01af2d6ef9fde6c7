"""Closing the window while a file is read or analysed leaves stderr clean (no traceback)."""

from __future__ import annotations

import gc
import threading
import time

import numpy as np
import pytest
from PySide6.QtCore import QThreadPool

from vgyro_gui.io.writer import write_recording


@pytest.fixture(scope="module")
def large_recording(tmp_path_factory):
    """A CSV of 400 000 samples x 3 gyros (about 25 MB)."""
    path = tmp_path_factory.mktemp("large") / "large.csv"
    rng = np.random.default_rng(17)
    write_recording(path, None, rng.normal(0.0, 0.05, size=(400_000, 3)), rate_hz=100.0)
    return path


def _process_events_for(qapp, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        qapp.processEvents()
        time.sleep(0.02)


def test_closing_during_a_file_load_prints_no_traceback(qtbot, qapp, capfd, large_recording, monkeypatch):
    from vgyro_gui.gui import main_window as main_window_module
    from vgyro_gui.gui.app import make_application

    # the real read, held until the window is closing (a fast disk would otherwise finish first)
    started, go_on = threading.Event(), threading.Event()
    real_open = main_window_module.read_recording

    def held_open(*args, **kwargs):
        started.set()
        go_on.wait(20)
        return real_open(*args, **kwargs)

    monkeypatch.setattr(main_window_module, "read_recording", held_open)
    make_application()
    window = main_window_module.MainWindow()
    window.show()
    qtbot.waitExposed(window)
    capfd.readouterr()
    window.open_file(str(large_recording))
    assert started.wait(20) and window._loader.running
    threading.Timer(0.3, go_on.set).start()
    window.close()  # waits for the read, whose result must go nowhere
    _process_events_for(qapp, 1.5)
    assert window.recording is None
    assert not window.analyses.running  # the read's result started no analysis
    window.deleteLater()
    del window
    _process_events_for(qapp, 0.2)
    gc.collect()
    QThreadPool.globalInstance().waitForDone(20000)  # any job still running reports to a deleted window
    _process_events_for(qapp, 0.2)
    err = capfd.readouterr().err
    assert "Traceback" not in err and "RuntimeError" not in err, err


def test_a_runner_that_is_shut_down_starts_and_reports_nothing(qtbot):
    from vgyro_gui.gui.workers import TaskRunner

    runner = TaskRunner()
    results = []
    runner.finished.connect(results.append)
    runner.shutdown()
    assert runner.submit(lambda progress: 42) == 0
    assert not runner.running
    runner.wait(5.0)
    qtbot.wait(100)
    assert results == []
