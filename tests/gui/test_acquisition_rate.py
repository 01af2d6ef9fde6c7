"""The source's rate belongs to the source: after a 62.5 Hz board (the shipped MIMU4444 description),
a 100 Hz device on another port is recorded at 100 Hz (its duration right, not 1.6 times too long);
a rate that the host clock disagrees with gives a warning, as ``vgyro record`` does.

Two simulated devices on real pseudo-terminals, read through pyserial."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.acquisition.frame_spec import shipped_descriptions
from vgyro_gui.acquisition.protocol import format_from_spec
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.io.loader import load_recording

#: frames recorded from the 100 Hz device (1.5 s)
FRAMES = 150


@pytest.fixture
def tab(qtbot):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab
    from vgyro_gui.gui.app import make_application

    make_application()
    widget = AcquisitionTab()
    qtbot.addWidget(widget)
    widget.show()
    yield widget
    widget.shutdown()


def choose_format(panel, data) -> None:
    """Pick a format in the list as the user does (its ``activated``)."""
    index = panel.format_box.findData(data)
    panel.format_box.setCurrentIndex(index)
    panel.format_box.activated.emit(index)


def test_a_second_device_is_recorded_at_its_own_rate_and_a_wrong_rate_is_warned(qtbot, tab, tmp_path):
    mimu = str(next(p for p in shipped_descriptions() if p.name == "mimu4444.toml"))
    panel = tab.source_panel
    board = SimulatedDevice(format_from_spec(mimu), rate_hz=62.5, seed=1)
    device = SimulatedDevice("ascii", rate_hz=100.0, seed=2)
    try:
        choose_format(panel, mimu)
        assert panel.rate_box.value() == 62.5  # the description's rate
        assert tab.connect_port(board.port)
        board.start()
        qtbot.waitUntil(lambda: tab.session.ring.total_written >= 20, timeout=10_000)
        assert tab.workspace.live.source.rate_hz == 62.5
        tab.disconnect_source()

        choose_format(panel, "ascii")  # the next device: a built-in format, another port
        panel.select_port(device.port)
        assert panel.rate_box.value() == 100.0  # the board's 62.5 Hz did not stay
        tab.record_panel.set_target(tmp_path / "second.csv")
        assert tab.connect_port(device.port)
        device.start()
        assert tab.start_recording()
        qtbot.waitUntil(lambda: tab.session.recorder.frames >= FRAMES, timeout=15_000)
        tab.stop_recording()
        recording = load_recording(tmp_path / "second.csv")
        assert recording.rate_hz == 100.0
        duration = recording.t[-1] - recording.t[0]
        assert duration == pytest.approx((recording.samples - 1) / 100.0)
        host_span = recording.host_t[-1] - recording.host_t[0]
        assert duration == pytest.approx(host_span, rel=0.1)  # the time the frames took to come
        assert tab.workspace.live.clock_warning is None and not tab.clock_warning.isVisible()

        tab.disconnect_source()  # the same device read at a rate typed wrong: the host clock says so
        panel.rate_box.setValue(62.5)
        assert tab.connect_port(device.port)
        qtbot.waitUntil(lambda: tab.clock_warning.isVisible(), timeout=10_000)
        text = tab.clock_warning.text()
        assert "by the host clock, not the 62.5 Hz" in text and device.port in text
        measured = float(text.split("frames come at ")[1].split(" Hz")[0])
        assert measured == pytest.approx(100.0, rel=0.1)
        tab.disconnect_source()
        assert not tab.clock_warning.isVisible()  # the warning went with its source
    finally:
        board.stop()
        device.stop()
    assert np.all(np.diff(recording.t) > 0)
