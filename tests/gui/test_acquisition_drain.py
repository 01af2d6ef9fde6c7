"""The Acquisition tab and the process that drains its port (``acquisition.port_drain``): a child that
dies is said once (the tab's ``error``, a dialog in the window) and replaced, the stream goes on; bytes
a full ring lost are shown beside the dropped frames; disconnecting leaves no child and no shared memory."""

from __future__ import annotations

import os
import signal

from vgyro_gui.acquisition.live_session import SourceChoice
from vgyro_gui.acquisition.serial_source import SourceStats
from vgyro_gui.acquisition.simulated_device import SimulatedDevice


def test_a_dead_reader_process_is_said_once_and_replaced(qtbot):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab

    tab = AcquisitionTab()
    qtbot.addWidget(tab)
    errors: list[str] = []
    tab.error.connect(errors.append)
    with SimulatedDevice("ascii", rate_hz=200.0, seed=5) as device:
        try:
            assert tab.connect_source(SourceChoice(device.port, rate_hz=200.0))
            source = tab.session.source
            qtbot.waitUntil(lambda: source.stats.frames > 50, timeout=20_000)
            first = source.drain_pid
            os.kill(first, signal.SIGKILL)
            qtbot.waitUntil(lambda: bool(errors), timeout=20_000)
            assert len(errors) == 1 and "the process reading the port stopped" in errors[0], errors
            qtbot.waitUntil(lambda: source.drain_pid not in (None, first), timeout=20_000)
            frames = source.stats.frames
            qtbot.waitUntil(lambda: source.stats.frames > frames + 50, timeout=20_000)
            assert len(errors) == 1  # said once
        finally:
            tab.shutdown()
    assert not [n for n in os.listdir("/dev/shm") if n.startswith(f"vgyro-drain-{os.getpid()}-")]


def test_bytes_lost_to_a_full_ring_are_shown_beside_the_dropped_frames(qtbot):
    from vgyro_gui.gui.acquisition.status_panel import StatusPanel

    panel = StatusPanel()
    qtbot.addWidget(panel)
    stats = SourceStats("connected", 1000, 52, 1, 0, 0, 1000.0, (), lost_bytes=5512)
    panel.set_counters(stats)
    assert panel.counter_labels["dropped"].text() == "52 (5,512 B: buffer full)"
    panel.set_counters(SourceStats("connected", 1000, 0, 0, 0, 0, 1000.0, ()))
    assert panel.counter_labels["dropped"].text() == "0"
