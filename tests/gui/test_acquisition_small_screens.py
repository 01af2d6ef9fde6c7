"""The Acquisition tab on small screens: at the 1024 x 700 window's size every control of the source
panel and the view bar gets at least its minimum width (nothing cut), and what does not fit in height
scrolls; the port's name shows from its start."""

from __future__ import annotations

from PySide6.QtWidgets import QAbstractButton, QComboBox
from test_acquisition_tab import acquisition_threads, tab  # noqa: F401 (the fixture)

from vgyro_gui.gui.acquisition.source_panel import SIMULATED_LABEL


def test_at_1024_by_700_no_control_is_cut_and_the_side_scrolls(qtbot, tab):  # noqa: F811
    tab.resize(1000, 620)  # a 1024 x 700 window less its frame, menu, tab bar and status bar
    qtbot.waitUntil(lambda: tab.width() == 1000, timeout=5000)
    assert tab.minimumSizeHint().width() <= 1000  # no horizontal scrolling needed
    controls = [*tab.source_panel.findChildren(QComboBox), *tab.source_panel.findChildren(QAbstractButton)]
    controls += [tab.window_box, tab.follow_button, tab.freeze_button, tab.channel_picker, tab.console_button]

    def nothing_cut() -> None:  # once the layout has settled (waited for, not a fixed 50 ms)
        for widget in controls:
            assert widget.width() >= widget.minimumSizeHint().width(), widget
            assert widget.mapTo(tab, widget.rect().bottomRight()).x() <= tab.width()

    qtbot.waitUntil(nothing_cut, timeout=5000)
    # the status scrolls when it is taller than the window; the recording stays below it
    side = tab.side_scroll
    assert side.widget().minimumSizeHint().height() > side.height()
    assert side.verticalScrollBar().maximum() > 0
    line = tab.source_panel.port_box.lineEdit()
    assert line.text() == SIMULATED_LABEL and line.cursorPosition() == 0
