"""The window streaming a 24-gyro board at 1280 x 800 and at 1024 x 600: Record, Mark and Analyse in
the window's visible area without scrolling, the status table's labels apart (none overlapping,
none left over from the 3 gyros before), the plots and the status each with room."""

from __future__ import annotations

import pytest
from mimu_decode import SPEC
from PySide6.QtCore import QRect
from PySide6.QtWidgets import QLabel, QScrollArea

from vgyro_gui.acquisition.live_session import SourceChoice


def visible_in_window(widget, window) -> bool:
    """Whether all of ``widget`` shows in ``window``: inside it, and inside every scroll area's
    viewport on the way (not scrolled away)."""
    rect = QRect(widget.mapTo(window, widget.rect().topLeft()), widget.size())
    if not window.rect().contains(rect):
        return False
    parent = widget.parentWidget()
    while parent is not None and parent is not window:
        if isinstance(parent, QScrollArea):
            viewport = parent.viewport()
            shown = QRect(viewport.mapTo(window, viewport.rect().topLeft()), viewport.size())
            if not shown.contains(rect):
                return False
        parent = parent.parentWidget()
    return True


def overlapping(labels: list[QLabel]) -> list[tuple[str, str]]:
    """Pairs of visible labels whose rectangles intersect."""
    rects = [(label.text(), label.geometry()) for label in labels if label.isVisible()]
    return [(a, b) for i, (a, ra) in enumerate(rects) for b, rb in rects[i + 1 :] if ra.intersects(rb)]


@pytest.mark.parametrize("size", [(1280, 800), (1024, 600)])
def test_24_gyros_fit_the_window_with_record_and_mark_in_view(qtbot, main_window, size):
    tab = main_window.acquisition_tab
    main_window.resize(*size)
    qtbot.waitUntil(lambda: main_window.size().toTuple() == size, timeout=5000)
    assert tab.connect_source(SourceChoice(None, rate_hz=62.5, frame_spec=str(SPEC)))
    qtbot.waitUntil(lambda: tab.status_panel.counter_labels["rate_hz"].text() != "-", timeout=10000)
    for widget in (tab.record_panel.record_button, tab.record_panel.mark_button, tab.analyse_button):
        qtbot.waitUntil(lambda w=widget: visible_in_window(w, main_window), timeout=5000)
    assert tab.plots.height() >= 250 and tab.plots.width() >= 550  # four overlaid plots, readable
    assert tab.side_scroll.viewport().height() >= 150  # the status: badge and counters, then scrolls
    box = tab.status_panel.gyro_scroll.widget()
    labels = [w for w in box.findChildren(QLabel) if w.parentWidget() is box]
    assert len([w for w in labels if w.isVisible()]) == 4 + 8 * 4  # headers, then IMU and its x, y, z
    assert overlapping(labels) == []


def test_changing_the_channels_leaves_no_stale_label(qtbot):
    from vgyro_gui.gui.acquisition.status_panel import StatusPanel

    panel = StatusPanel()
    qtbot.addWidget(panel)
    panel.show()
    panel.set_channels(["gyro1", "gyro2", "gyro3"])
    qtbot.wait(20)
    panel.set_channels([f"gyro{i}_{a}" for i in range(1, 9) for a in "xyz"])
    box = panel.gyro_scroll.widget()
    labels = [w for w in box.findChildren(QLabel) if w.parentWidget() is box]
    assert len(labels) == 4 + 8 * 4  # none of the 3 gyros' rows kept
    rows = [w.text().rsplit(" ", 1)[-1] for w in labels if "span" in w.text()]
    assert rows == [f"gyro{i}" for i in range(1, 9)]  # a row per IMU
    qtbot.wait(20)
    assert overlapping(labels) == []
