"""A 24-gyro board at 1 kHz on a real pseudo-terminal, in a process of its own (``vgyro serve-sim``),
read by the Acquisition tab while its GUI thread is kept busy by one long slot (Python work and
repaints of the 24 gyros' plots, the event loop held the whole time): no frame is lost, neither on the
way (the reader's sequence gaps) nor at the board (its queue overflowing because the port was not
drained), and every frame read is recorded.

The reader drains the port on its own thread; a busy GUI thread takes the GIL from it only for an
interpreter switch interval at a time (5 ms) or one paint (some 10 ms for 24 gyros), far less than what
the kernel holds for a late reader (~0.6 s of the board's frames), so the long slot cannot cost a frame.
What would: one call that holds the GIL for longer than that (tried: a 2.4 s ``sorted`` of 3e6 floats
in the slot instead, and the board overflowed).
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from PySide6.QtCore import QTimer

from vgyro_gui.acquisition.live_session import SourceChoice

MIMU = str(Path(__file__).resolve().parents[2] / "resources" / "frames" / "mimu4444.toml")
RATE_HZ = 1000.0
#: how long the slot keeps the GUI thread busy, s
BUSY_S = 3.0


def serve_board() -> tuple[subprocess.Popen, str]:
    """``vgyro serve-sim`` of the MIMU4444 board at 1 kHz and its port's path."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--frame-spec", MIMU, "--rate", f"{RATE_HZ:g}"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    return proc, proc.stdout.readline().strip()


def busy_slot(tab, seconds: float) -> None:
    """Hold the GUI thread for ``seconds``: Python work and full repaints of the live plots."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        tab.plots.refresh()
        tab.plots.viewport().repaint()
        sum(i * i for i in range(20_000))


@pytest.mark.slow
def test_a_busy_gui_thread_loses_no_frame_of_a_1khz_24_gyro_board(qtbot, tmp_path):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab
    from vgyro_gui.gui.app import make_application

    make_application()
    board, port = serve_board()
    tab = AcquisitionTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 760)
    tab.show()
    qtbot.waitExposed(tab)
    try:
        assert port, "serve-sim gave no port"
        assert tab.start_recording(tmp_path / "busy.csv")  # armed: from the first frame on
        assert tab.connect_source(SourceChoice(port, rate_hz=RATE_HZ, frame_spec=MIMU))
        session = tab.session
        qtbot.waitUntil(lambda: session.stats().frames > 500, timeout=20_000)
        before = session.stats().frames
        slot_ran = []
        QTimer.singleShot(0, lambda: (busy_slot(tab, BUSY_S), slot_ran.append(True)))
        qtbot.waitUntil(lambda: bool(slot_ran), timeout=int(BUSY_S * 1000) + 20_000)
        qtbot.wait(500)  # the frames of the busy spell reach the ring and the recorder
        stats = session.stats()
        recorded = session.recorded_frames
    finally:
        tab.shutdown()
        board.send_signal(signal.SIGTERM)
        _, said = board.communicate(timeout=30)
    overflowed = re.search(r"(\d+) overflowed", said)
    assert overflowed is not None, said
    assert int(overflowed.group(1)) == 0  # the port was drained the whole time
    assert stats.dropped == 0
    assert stats.frames - before >= 0.9 * RATE_HZ * BUSY_S  # read during the busy spell, not after
    assert recorded == stats.frames
