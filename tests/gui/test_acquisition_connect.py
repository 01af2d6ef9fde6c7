"""Connect without freezing the window (gui.acquisition.session_starter): the process that drains a
real port (a simulated device's pseudo-terminal) starts off the GUI thread, which keeps running its
timers meanwhile, with "CONNECTING..." shown; a port that will not open is still one clear error, and a
window closed while connecting leaves nothing running."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time

import pytest
from PySide6.QtCore import Qt, QTimer
from test_acquisition_tab import tab  # noqa: F401 (the fixture: every acquisition thread stopped after)

from vgyro_gui.acquisition import port_drain
from vgyro_gui.acquisition.simulated_device import SimulatedDevice

#: added before the child's start, s: the 0.2 s of a quiet machine made as long as a loaded one's
#: (round 11: up to 1.7 s), so that a GUI thread held by the start would show a long silence, and
#: one stall of a loaded machine's (0.3-0.5 s seen with nothing on the GUI thread) would not
SLOW_START_S = 1.0
TICK_MS = 20


@pytest.fixture
def slow_start(monkeypatch):
    """``PortDrain.start`` made :data:`SLOW_START_S` slower; what it ran on and when: (thread, t0, t1)."""
    calls: list[tuple[threading.Thread, float, float]] = []
    real = port_drain.PortDrain.start

    def start(self):
        t0 = time.monotonic()
        time.sleep(SLOW_START_S)
        try:
            return real(self)
        finally:
            calls.append((threading.current_thread(), t0, time.monotonic()))

    monkeypatch.setattr(port_drain.PortDrain, "start", start)
    return calls


def ticking() -> tuple[QTimer, list[float]]:
    """A GUI-thread timer every :data:`TICK_MS` and the times it fired at."""
    ticks: list[float] = []
    timer = QTimer()
    timer.setInterval(TICK_MS)
    timer.timeout.connect(lambda: ticks.append(time.monotonic()))
    timer.start()
    return timer, ticks


def no_drain_left() -> bool:
    shared = [n for n in os.listdir("/dev/shm") if n.startswith(f"vgyro-drain-{os.getpid()}-")]
    return not shared and not multiprocessing.active_children()


def test_the_window_runs_while_connect_starts_the_ports_reader_process(qtbot, tab, slow_start):  # noqa: F811 (the imported fixture)
    with SimulatedDevice("ascii", rate_hz=200.0, seed=3) as device:
        tab.source_panel.select_port(device.port)
        tab.source_panel.rate_box.setValue(200.0)
        timer, ticks = ticking()
        qtbot.mouseClick(tab.source_panel.connect_button, Qt.MouseButton.LeftButton)
        # the click returned before the reader runs: the operator sees why nothing streams yet
        assert tab.session is None and tab.status_panel.state == "connecting"
        button = tab.source_panel.connect_button
        assert button.text() == "Connecting..." and not button.isEnabled()
        qtbot.waitUntil(lambda: tab.session is not None, timeout=60_000)
        timer.stop()
        assert tab.status_panel.state == "connected" and button.text() == "Disconnect" and button.isEnabled()
        qtbot.waitUntil(lambda: tab.session.stats().frames > 20, timeout=20_000)
    [(thread, t0, t1)] = slow_start
    assert thread is not threading.main_thread()
    during = [t for t in ticks if t0 <= t <= t1]
    gaps = [b - a for a, b in zip([t0, *during], [*during, t1])]
    # held by the start, the GUI thread would not tick at all for SLOW_START_S + the spawn
    assert len(during) >= 0.25 * (t1 - t0) * 1000 / TICK_MS, (len(during), t1 - t0)
    assert max(gaps) < 0.6 * (t1 - t0), gaps


def test_connect_source_waits_for_the_outcome_with_the_window_live(qtbot, tab, slow_start):  # noqa: F811 (the imported fixture)
    from vgyro_gui.acquisition.live_session import SourceChoice

    with SimulatedDevice("ascii", rate_hz=200.0, seed=4) as device:
        timer, ticks = ticking()
        start = time.monotonic()
        assert tab.connect_source(SourceChoice(device.port, rate_hz=200.0))  # returns once it streams
        timer.stop()
        assert tab.session is not None and tab.status_panel.state == "connected"
    assert len([t for t in ticks if t >= start]) >= 0.25 * SLOW_START_S * 1000 / TICK_MS


def test_a_port_that_will_not_open_is_one_error_after_connecting(qtbot, tab, tmp_path):  # noqa: F811 (the imported fixture)
    bad = str(tmp_path / "ttyNOPE0")
    tab.source_panel.select_port(bad)
    errors: list[str] = []
    tab.error.connect(errors.append)
    qtbot.mouseClick(tab.source_panel.connect_button, Qt.MouseButton.LeftButton)
    assert tab.status_panel.state == "connecting"
    qtbot.waitUntil(lambda: bool(errors), timeout=60_000)
    assert len(errors) == 1 and bad in errors[0] and "\n" not in errors[0] and "Traceback" not in errors[0]
    assert tab.session is None and tab.status_panel.state == "disconnected"
    assert tab.source_panel.connect_button.text() == "Connect" and tab.source_panel.connect_button.isEnabled()
    assert no_drain_left()


def test_a_window_closed_while_connecting_leaves_nothing_running(qtbot, tab, slow_start):  # noqa: F811 (the imported fixture)
    with SimulatedDevice("ascii", rate_hz=200.0, seed=5) as device:
        tab.source_panel.select_port(device.port)
        qtbot.mouseClick(tab.source_panel.connect_button, Qt.MouseButton.LeftButton)
        assert tab.status_panel.state == "connecting"
        tab.shutdown()  # the window closing: waits for the start, then stops what it started
        assert tab.session is None and no_drain_left()
        qtbot.wait(100)  # the start's hand-over, queued meanwhile, finds nothing to hand over
        assert tab.session is None and no_drain_left()


def test_a_bug_in_the_start_reaches_the_crash_report_and_the_tab_is_usable_again(qtbot, tab, monkeypatch):  # noqa: F811 (the imported fixture)
    from vgyro_gui.acquisition.live_session import LiveSession

    def broken(self, recorder=None, gate=None):
        raise ZeroDivisionError("a bug in the start")

    monkeypatch.setattr(LiveSession, "start", broken)
    with qtbot.captureExceptions() as raised:
        qtbot.mouseClick(tab.source_panel.connect_button, Qt.MouseButton.LeftButton)  # the simulated array
        qtbot.waitUntil(lambda: bool(raised), timeout=30_000)
    assert isinstance(raised[0][1], ZeroDivisionError)  # not swallowed: the window's excepthook shows it
    assert tab.session is None and tab.status_panel.state == "disconnected"
    assert tab.source_panel.connect_button.text() == "Connect" and tab.source_panel.connect_button.isEnabled()
