"""A 24-gyro board at 1 kHz on a real pseudo-terminal, in a process of its own (``vgyro serve-sim``),
read by the Acquisition tab while the window's process is held for seconds: its reader thread stalled
(one block's hand-over waits 3 s) and its GUI thread busy in one long slot that holds the GIL (repaints
of the 24 gyros' plots and sorts of millions of floats, each a C call that never lets go of the GIL
for a second or more). The port is drained by a process of its own (``acquisition.port_drain``), so
nothing is lost at the board (its queue overflowing because the port was not drained), nor on the way
(the reader's sequence gaps): every frame is read, late, and recorded.

Before the drain, the reader thread drained the port itself: a sort holding the GIL for 2.4 s in the
slot made the board overflow. The same run with a shared ring too small for the stall (64 KiB, 0.6 s
of the board) loses frames, and they are counted (bytes lost, frames dropped), never silent: that is
the second case, and the check that the first can fail.
"""

from __future__ import annotations

import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from PySide6.QtCore import QTimer

from vgyro_gui.acquisition import serial_source
from vgyro_gui.acquisition.live_session import SourceChoice

MIMU = str(Path(__file__).resolve().parents[2] / "resources" / "frames" / "mimu4444.toml")
RATE_HZ = 1000.0
#: how long the slot keeps the GUI thread busy, and the reader's stall, s
BUSY_S = 3.0
#: floats each sort in the slot sorts (about a second a sort, the GIL held throughout)
SORTED = 1_500_000


def serve_board() -> tuple[subprocess.Popen, str]:
    """``vgyro serve-sim`` of the MIMU4444 board at 1 kHz and its port's path."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--frame-spec", MIMU, "--rate", f"{RATE_HZ:g}"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    return proc, proc.stdout.readline().strip()


def busy_slot(tab, seconds: float, floats: list[float]) -> None:
    """Hold the GUI thread for ``seconds``: full repaints of the live plots, and sorts (the GIL held)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        tab.plots.refresh()
        tab.plots.viewport().repaint()
        sorted(floats)


def stall_once(dispatch, seconds: float):
    """``dispatch`` (the session's hand-over of a block, on the reader thread) that waits ``seconds``
    at its first call."""
    stalled = []

    def stalling(block) -> None:
        if not stalled:
            stalled.append(True)
            time.sleep(seconds)
        dispatch(block)

    return stalling


@pytest.mark.slow
@pytest.mark.parametrize("ring_bytes", [None, 64 * 1024], ids=["default ring", "ring too small"])
def test_a_held_reader_and_gui_thread_lose_no_frame_of_a_1khz_24_gyro_board(
    qtbot, tmp_path, monkeypatch, ring_bytes
):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab
    from vgyro_gui.gui.app import make_application

    if ring_bytes is not None:
        monkeypatch.setattr(serial_source, "RING_BYTES", ring_bytes)
    floats = [random.random() for _ in range(SORTED)]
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
        before, start = session.stats().frames, time.monotonic()
        session.source.on_frames = stall_once(session.source.on_frames, BUSY_S)
        slot_ran = []
        QTimer.singleShot(0, lambda: (busy_slot(tab, BUSY_S, floats), slot_ran.append(True)))
        qtbot.waitUntil(lambda: bool(slot_ran), timeout=int(BUSY_S * 1000) + 30_000)
        held_s = time.monotonic() - start
        # the frames of the held spell are read late, and every one reaches the ring and the recorder
        wanted = before + 0.9 * RATE_HZ * held_s
        qtbot.waitUntil(lambda: session.stats().frames + session.stats().dropped >= wanted, timeout=30_000)
    finally:  # the board first: once the window lets go of the port, the board's queue fills
        board.send_signal(signal.SIGTERM)
        _, said = board.communicate(timeout=30)
        tab.shutdown()
    stats = session.stats()  # the reader stopped: every frame it read went to the recorder
    recorded = session.recorded_frames
    overflowed = re.search(r"(\d+) overflowed", said)
    assert overflowed is not None, said
    assert int(overflowed.group(1)) == 0  # the port was drained the whole time, whatever the window did
    assert recorded == stats.frames
    if ring_bytes is None:
        assert stats.dropped == 0 and stats.lost_bytes == 0
    else:  # lost in the window's process, and said so
        assert stats.lost_bytes > 0 and stats.dropped > 0
