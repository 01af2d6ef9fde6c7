"""Reading a file in the main window: the status bar's progress follows the bytes read, and Cancel
stops the parser itself (the worker ends), leaving the open recording as it was."""

from __future__ import annotations

import time

from PySide6.QtCore import Qt


def test_cancel_stops_the_read_and_keeps_the_open_recording(qtbot, main_window, tmp_path, capfd):
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    qtbot.waitUntil(lambda: not main_window.analyses.running, timeout=30000)
    before = main_window.recording
    big = tmp_path / "big.csv"
    big.write_text("gyro1,gyro2,gyro3\n" + "0.125,-0.25,0.5\n" * 2_500_000)  # 40 MB: seconds to parse
    fractions = []
    main_window._loader.progress.connect(fractions.append)

    main_window.open_file(str(big), remember=False)
    assert main_window.busy.isVisible() and main_window.busy.maximum() == 1000
    qtbot.waitUntil(lambda: main_window.busy.value() > 0, timeout=20000)  # the bar moves with bytes read
    qtbot.mouseClick(main_window.busy_cancel, Qt.LeftButton)
    start = time.perf_counter()
    assert main_window._loader.wait(5.0)  # the parser stopped: no job of the loader is executing
    stopped = time.perf_counter() - start
    qtbot.waitUntil(lambda: not main_window._loader.running, timeout=5000)

    with capfd.disabled():
        print(
            f"worker ended {stopped * 1000:.0f} ms after Cancel, at {100 * fractions[-1]:.0f} % of the file"
        )
    assert stopped < 3.0  # one 1 MB block (~20 ms at low load); the margin is for a loaded machine
    # the cancel lands mid-file, or (a loaded machine: the click queued behind the read) in the
    # checks after the last byte; the open recording stays either way
    assert 0 < fractions[-1] <= 1 and fractions == sorted(fractions)
    assert main_window.recording is before
    assert main_window.statusBar().currentMessage() == "Reading cancelled"
    assert main_window.error_dialog is None
    assert not main_window.busy.isVisible()
    assert "Traceback" not in capfd.readouterr().err


def test_the_analysis_of_a_long_record_shows_its_progress_and_cancel_leaves_the_window_usable(
    qtbot, main_window, tmp_path, capfd
):
    """After the read, the Allan analysis's progress reaches the status bar; Cancel stops it (the
    worker ends at its next progress report), the record stays open, and the window opens the next."""
    import numpy as np

    path = tmp_path / "long.npz"  # 17 min at 1 kHz x 3: seconds of analysis on this machine
    rng = np.random.default_rng(11)
    np.savez(path, gyros=rng.standard_normal((1_000_000, 3)) * 0.01, rate_hz=np.array(1000.0))
    fractions = []
    main_window.analyses.progress.connect(fractions.append)
    main_window.open_file(str(path), remember=False)
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=30000)
    qtbot.waitUntil(lambda: len(fractions) >= 2 and fractions[-1] > 0, timeout=60000)
    assert main_window.analyses.running and main_window.busy.isVisible() and main_window.busy.value() > 0
    qtbot.mouseClick(main_window.busy_cancel, Qt.LeftButton)
    start = time.perf_counter()
    qtbot.waitUntil(lambda: not main_window.analyses.running, timeout=60000)
    stopped = time.perf_counter() - start
    with capfd.disabled():
        print(f"analysis ended {stopped * 1000:.0f} ms after Cancel, at {100 * fractions[-1]:.0f} %")
    assert fractions[-1] < 1.0 and fractions == sorted(fractions)
    assert main_window.workspace.analysis is None  # nothing half-done was published
    assert main_window.recording.gyros.shape == (1_000_000, 3)  # the record stays open
    assert not main_window.busy.isVisible() and main_window.error_dialog is None
    assert main_window.allan_tab.status.text().startswith("Analysis cancelled")

    main_window.open_sample()  # the window is usable: the next file opens and is analysed
    qtbot.waitUntil(
        lambda: main_window.recording is not None and main_window.recording.gyros.shape[0] < 10**5
    )
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=60000)
    assert "Traceback" not in capfd.readouterr().err
