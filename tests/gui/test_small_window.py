"""A 1024 x 600 window with the demo's 24 gyros: the Acquisition tab needs no sideways scrolling
(its view bar scrolls instead), so Disconnect, Record and Mark are in view; the Channels button
has room for its count and its menu arrow; ``vgyro gui --geometry WxH``."""

from __future__ import annotations

import argparse

import pytest
from mimu_decode import SPEC
from PySide6.QtGui import QFontMetrics
from PySide6.QtWidgets import QStyle
from test_acquisition_geometry import visible_in_window

from vgyro_gui.acquisition.live_session import SourceChoice
from vgyro_gui.commands.gui import window_size
from vgyro_gui.gui.widgets.channel_picker import ChannelPicker


def test_at_1024_by_600_24_gyros_need_no_sideways_scrolling(qtbot, main_window):
    tab = main_window.acquisition_tab
    main_window.resize(1024, 600)
    qtbot.waitUntil(lambda: main_window.size().toTuple() == (1024, 600), timeout=5000)
    assert tab.connect_source(SourceChoice(None, rate_hz=62.5, frame_spec=str(SPEC)))
    qtbot.waitUntil(lambda: len(tab.channel_picker.names) == 24, timeout=10000)
    tab.kind_box.show()  # the widest bar: the channel kinds offered too (a board with accelerometers)
    area = main_window.tabs.currentWidget()
    qtbot.waitUntil(lambda: tab.minimumSizeHint().width() <= area.viewport().width(), timeout=5000)
    assert area.horizontalScrollBar().maximum() == 0
    record = tab.record_panel
    for button in (record.record_button, record.mark_button, tab.source_panel.connect_button):
        qtbot.waitUntil(lambda b=button: visible_in_window(b, main_window), timeout=5000)


def test_the_channels_button_has_room_for_its_count_and_arrow(qtbot):
    picker = ChannelPicker("Channels")
    qtbot.addWidget(picker)
    picker.set_names([f"gyro{i}" for i in range(1, 4)])
    assert picker.text() == "Channels 3/3"
    text = QFontMetrics(picker.font()).horizontalAdvance(picker.text())
    arrow = picker.style().pixelMetric(QStyle.PM_MenuButtonIndicator, None, picker)
    assert picker.sizeHint().width() >= text + arrow and picker.minimumSizeHint() == picker.sizeHint()


def test_geometry_is_width_x_height():
    assert window_size("1024x600") == (1024, 600) and window_size("1280X800") == (1280, 800)
    for bad in ("1024", "0x600", "axb", "1024x-1"):
        with pytest.raises(argparse.ArgumentTypeError, match="WIDTHxHEIGHT"):
            window_size(bad)
