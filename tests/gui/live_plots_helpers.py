"""Live plots on screen for the tests: the widget shown, and an empty ring buffer and history."""

from __future__ import annotations

from vgyro_gui.acquisition.live_session import LiveHistory
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.gui.acquisition.live_plots import LivePlots


def shown_plots(qtbot, gyros: int, height: int, capacity: int) -> tuple[LivePlots, RingBuffer, LiveHistory]:
    """``LivePlots`` of ``gyros`` gyros and a 10 s window, 900 x ``height`` px, exposed; with a ring
    buffer and a history of ``capacity`` frames to stream into it."""
    plots = LivePlots(n_gyros=gyros, window_s=10.0)
    qtbot.addWidget(plots)
    plots.resize(900, height)
    plots.show()
    qtbot.waitExposed(plots)
    return plots, RingBuffer(capacity, gyros), LiveHistory(capacity, gyros)
