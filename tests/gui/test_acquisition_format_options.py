"""The Acquisition tab's built-in format options (Options…): a 6-gyro int16 binary layout set in the
dialog reads a device on a pty speaking it, frame for frame; a bad option stays in the dialog."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication
from test_acquisition_tab import acquisition_threads, tab  # noqa: F401 (the fixture)

from vgyro_gui.acquisition.protocol import BinaryFormat
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.gui.acquisition.format_dialog import FormatOptionsDialog

SCALE = 0.01  # deg/s per count


def fill_the_dialog(qtbot, options: dict) -> None:
    """When the Options… dialog opens: set ``options`` in its widgets and press OK."""

    def fill() -> None:
        dialog = QApplication.activeModalWidget()
        assert isinstance(dialog, FormatOptionsDialog)
        dialog.widgets["gyros"].setValue(options["gyros"])
        box = dialog.widgets["encoding"]
        box.setCurrentIndex(box.findData(options["encoding"]))
        dialog.widgets["scale"].setValue(options["scale"])
        dialog.accept()

    QTimer.singleShot(200, fill)


def test_a_six_gyro_int16_layout_set_in_the_gui_reads_a_device_speaking_it(qtbot, tab):  # noqa: F811
    panel = tab.source_panel
    panel.format_box.setCurrentIndex(panel.format_box.findData("binary"))
    fill_the_dialog(qtbot, {"gyros": 6, "encoding": "int16", "scale": SCALE})
    panel.options_button.click()
    assert panel.format_options() == {"gyros": 6, "encoding": "int16", "scale": SCALE}
    assert "gyros=6, encoding=int16, scale=0.01" in panel.options_button.toolTip()

    device = SimulatedDevice(BinaryFormat(n_gyros=6, encoding="int16", scale=SCALE), rate_hz=100.0, seed=11)
    try:
        assert tab.connect_port(device.port)
        device.start()  # after the reader: it sees sequence number 0 first
        assert tab.session.fmt.n_gyros == 6 and len(tab.plots.names) == 6
        qtbot.waitUntil(lambda: tab.session.ring.total_written >= 200, timeout=10000)
        stats = tab.session.stats()
        span = tab.session.ring.snapshot()
        tab.disconnect_source()
    finally:
        device.stop()
    assert stats.parse_errors == 0 and stats.checksum_errors == 0 and stats.dropped == 0
    noises = [PAPER_PRESET[i % 3] for i in range(6)]
    sent = ArraySimulator(noises, 100.0, seed=11).next_block(int(span.seq[-1]) + 1)[span.seq]
    np.testing.assert_allclose(span.rates, np.clip(np.round(sent / SCALE), -32768, 32767) * SCALE, atol=1e-12)
    assert acquisition_threads() == []
    # the choice is remembered with its options
    panel.restore()
    assert panel.choice().format_options == (("gyros", 6), ("encoding", "int16"), ("scale", SCALE))


def test_an_option_the_format_rejects_stays_in_the_dialog(qtbot):
    dialog = FormatOptionsDialog("ascii", {"gyros": 3})
    qtbot.addWidget(dialog)
    dialog.widgets["columns"].setText("seq,g1")  # no column for gyros 2 and 3
    dialog.accept()
    assert dialog.result() == 0 and "g2" in dialog.message.text()
    assert dialog.options == {"gyros": 3}  # unchanged
    dialog.widgets["columns"].setText("seq,t,g1,g2,g3")
    dialog.accept()
    assert dialog.result() == 1 and dialog.options == {"gyros": 3, "columns": "seq,t,g1,g2,g3"}
