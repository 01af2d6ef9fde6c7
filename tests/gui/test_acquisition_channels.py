"""The Acquisition tab with frame descriptions: 24 gyros and the channel picker, a malformed
description as a dialog, the amber "no valid frames" state with the raw console, and Send."""

from __future__ import annotations

import os
import tty

from mimu_decode import SPEC
from test_acquisition_tab import acquisition_threads, tab  # noqa: F401 (the fixture)

from vgyro_gui.acquisition.live_session import SourceChoice
from vgyro_gui.acquisition.simulated_device import SimulatedDevice


def test_a_24_gyro_board_is_drawn_overlaid_then_as_picked_and_recorded(qtbot, tab, tmp_path):  # noqa: F811
    assert tab.connect_source(SourceChoice(None, rate_hz=100.0, frame_spec=str(SPEC)))
    assert tab.plots.names[:2] == ["gyro1_x", "gyro1_y"] and len(tab.plots.names) == 24
    qtbot.waitUntil(lambda: len(tab.history) >= 50, timeout=10000)
    assert len(tab.plots.curves) == 24 and len(tab.plots.plots) == 4 and tab.plots.overlaid  # 6 in each
    assert tab.channel_picker.text() == "Channels 24/24" and len(tab.status_panel.gyro_labels) == 24
    tab.channel_picker.set_selected([0, 5])
    assert tab.channel_picker.text() == "Channels 2/24"
    assert len(tab.plots.plots) == 2 and tab.plots.columns == [0, 5]
    tab.plots.refresh()
    t, y = tab.plots.curves[1].getOriginalDataset()  # gyro 6's frames, peak-decimated to the pixels
    assert (y.min(), y.max()) == (tab.history.rates[:, 5].min(), tab.history.rates[:, 5].max())
    out = tmp_path / "board.csv"
    assert tab.start_recording(out)
    start = tab.session.recorded_frames
    qtbot.waitUntil(lambda: tab.session.recorded_frames >= start + 30, timeout=10000)
    tab.stop_recording()
    header = next(line for line in out.read_text().splitlines() if not line.startswith("#")).split(",")
    assert len(header) == 3 + 24 + 24 and header[3] == "gyro1_x" and header[27] == "acc1_x"


def test_a_malformed_description_is_an_error_and_changes_nothing(qtbot, tab, tmp_path):  # noqa: F811 (the imported fixture)
    errors = []
    tab.error.connect(errors.append)
    before = tab.source_panel.format_box.currentText()
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.read_text().replace("over = [0, 103]", "over = [0, 200]"))
    assert not tab.source_panel.load_description(str(bad))
    assert errors and errors[0].startswith(f"{bad}: fields[") and ".over: bytes 0..200" in errors[0]
    assert tab.source_panel.format_box.currentText() == before
    # a description that broke after it was chosen: connecting is an error, nothing starts
    good = tmp_path / "good.toml"
    good.write_text(SPEC.read_text())
    assert tab.source_panel.load_description(str(good))
    good.write_text("not = = toml")
    assert not tab.connect_simulated()
    assert "good.toml: not a valid toml" in errors[-1] and tab.session is None
    assert acquisition_threads() == []


def test_bytes_without_frames_turn_the_badge_amber_and_the_raw_console_shows_them(qtbot, tab):  # noqa: F811 (the imported fixture)
    with SimulatedDevice("ascii", rate_hz=100.0, seed=3) as device:
        panel = tab.source_panel
        panel.format_box.setCurrentIndex(panel.format_box.findData("binary"))  # the wrong format
        assert tab.connect_port(device.port)
        qtbot.waitUntil(lambda: tab.status_panel.state == "no_frames", timeout=10000)
        assert "no valid frames: check format/baud" in tab.status_panel.badge.text()
        assert tab.status_panel.counter_labels["share"].text() == "0.0 %"
        tab.console_button.setChecked(True)
        qtbot.waitUntil(lambda: "2C" in tab.raw_console.view.toPlainText(), timeout=5000)  # the commas
        tab.raw_console.pause_box.setChecked(True)
        frozen = tab.raw_console.view.toPlainText()
        qtbot.wait(600)
        assert tab.raw_console.view.toPlainText() == frozen
        tab.disconnect_source()
    assert tab.status_panel.state == "disconnected"


def test_send_writes_a_line_or_hex_bytes_to_the_device(qtbot, tab):  # noqa: F811 (the imported fixture)
    errors = []
    tab.error.connect(errors.append)
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        assert tab.connect_port(os.ttyname(slave))
        console = tab.raw_console
        console.send_edit.setText("START")
        console.send_button.click()
        console.mode_box.setCurrentText("Hex bytes")
        console.send_edit.setText("AA 01 ff")
        console.send_button.click()
        console.send_edit.setText("AZ")
        console.send_button.click()
        got = b""
        while len(got) < 9:
            got += os.read(master, 64)
        assert got == b"START\r\n\xaa\x01\xff"
        assert errors == ["send: 'AZ' is not hex bytes (e.g. AA 01 FF)"]
        tab.disconnect_source()
    finally:
        os.close(master)
        os.close(slave)
