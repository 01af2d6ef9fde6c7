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
