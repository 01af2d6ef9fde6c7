"""A hidden widget's redraw waits for its next show (the Allan tab's comparison and array summary while
the operator watches another tab); a visible one, or one outside any shown window, redraws at once."""

from __future__ import annotations

from PySide6.QtWidgets import QLabel, QTabWidget

from vgyro_gui.gui.widgets.shown_refresh import ShownRefresh


def test_a_widget_on_a_hidden_tab_redraws_once_when_it_is_shown(qtbot):
    tabs = QTabWidget()
    qtbot.addWidget(tabs)
    front, back = QLabel("front"), QLabel("back")
    tabs.addTab(front, "front")
    tabs.addTab(back, "back")
    drawn: list[int] = []
    refresh = ShownRefresh(back, lambda: drawn.append(1))
    refresh()  # no window shown yet (a test, an export): at once
    assert drawn == [1]
    tabs.show()
    qtbot.waitExposed(tabs)
    for _ in range(3):  # three live analyses while the front tab shows
        refresh("an analysis")
    assert drawn == [1] and refresh.due
    tabs.setCurrentIndex(1)
    assert drawn == [1, 1] and not refresh.due  # once, as the tab shows
    refresh()
    assert drawn == [1, 1, 1]  # visible: at once
    tabs.setCurrentIndex(0)
    tabs.setCurrentIndex(1)
    assert drawn == [1, 1, 1]  # nothing waited: a show alone redraws nothing
