"""The three tabs as an operator sees them: one palette, no SI prefix on any axis, a coefficient table
that shows every gyro even when its analysis arrived while the Allan tab was hidden."""

from __future__ import annotations

import pyqtgraph as pg
from allan_helpers import ANALYSIS_TIMEOUT_MS, sample_recording
from fusion_helpers import RUN_TIMEOUT_MS
from PySide6.QtGui import QColor

from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.gui.widgets.palette import gyro_colour, output_colour


def _analyse_in_background(qtbot, window) -> None:
    """Open the sample while the Acquisition tab is in front; wait for the Allan fits and the fusion."""
    window.show_tab("acquisition")
    fusion = window.fusion_tab
    with qtbot.waitSignals([window.allan_tab.analysis_ready, fusion.fusion_finished], timeout=RUN_TIMEOUT_MS):
        window.allan_tab.set_recording(sample_recording())
    qtbot.waitUntil(lambda: not window.allan_tab.fit_panel.fitter.running, timeout=ANALYSIS_TIMEOUT_MS)


def test_table_shows_every_row_after_an_analysis_made_behind_another_tab(qtbot, main_window):
    main_window.resize(1024, 700)  # the smallest usable window: narrow columns, so long cells wrap
    _analyse_in_background(qtbot, main_window)
    table = main_window.allan_tab.fit_panel.table
    assert any(
        len(table.text(g, t)) > 15 for g in ("gyro1", "gyro2", "gyro3") for t in TERMS
    )  # rows that grow (Q's "0.001109 ± 0.000080" wraps in a column of a 1024 px window)
    main_window.show_tab("allan")
    qtbot.waitExposed(table)

    def every_row_shown() -> None:  # the height fit runs after the layout settles: waited for
        assert not table.verticalScrollBar().isVisible()
        bottom = table.viewport().height()
        for row in range(table.rowCount()):
            assert table.rowViewportPosition(row) >= 0
            assert table.rowViewportPosition(row) + table.rowHeight(row) <= bottom, f"row {row} clipped"

    qtbot.waitUntil(every_row_shown, timeout=5000)
    assert max(map(table.rowHeight, range(3))) > 1.5 * table.fontMetrics().lineSpacing()  # one wrapped
    main_window.allan_tab.controls.units.setCurrentText("rad/s")  # longer texts: still every row
    qtbot.waitUntil(every_row_shown, timeout=5000)


def _axes(window, tab) -> list[pg.AxisItem]:
    views = [v for v in window.findChildren(pg.GraphicsView) if tab.isAncestorOf(v)]
    return [item for v in views for item in v.scene().items() if isinstance(item, pg.AxisItem)]


def _assert_no_si_prefix(window, tab) -> None:
    axes = [a for a in _axes(window, tab) if a.isVisible()]
    assert len(axes) >= 2, tab
    for axis in axes:
        assert not axis.autoSIPrefix, axis.labelText
        assert axis.autoSIPrefixScale == 1.0 and "(x" not in axis.labelString(), axis.labelString()


def _shown_in_rad_s(qtbot, window) -> None:
    """Every tab drawn once, the Allan tab in rad/s (sigma down to 1e-5: pyqtgraph's "(x1e-05)")."""
    _analyse_in_background(qtbot, window)
    window.show_tab("allan")
    window.allan_tab.controls.units.setCurrentText("rad/s")
    for key in ("fusion", "allan", "acquisition"):
        window.show_tab(key)
        qtbot.wait(30)


def test_one_palette_and_no_si_prefix_on_the_allan_and_fusion_axes(qtbot, main_window):
    _shown_in_rad_s(qtbot, main_window)
    allan, fusion = main_window.allan_tab, main_window.fusion_tab
    for tab in (allan, fusion):
        _assert_no_si_prefix(main_window, tab)
    for i, name in enumerate(("gyro1", "gyro2", "gyro3")):
        expected = QColor(gyro_colour(i))
        assert allan.plot.curve_color(name) == expected
        assert fusion.plots.allan.curve_color(name) == expected
        assert allan.controls._drift_curves[i].opts["pen"].color() == expected
        assert fusion.plots._running_curves[f"gyro{i}"].opts["pen"].color() == expected
    vg1 = fusion.plots.allan.curve_color("VG1")
    assert vg1 == QColor(output_colour("vg1"))
    assert vg1 not in [QColor(gyro_colour(i)) for i in range(8)]


def test_no_si_prefix_on_the_acquisition_axes(qtbot, main_window):
    _shown_in_rad_s(qtbot, main_window)
    _assert_no_si_prefix(main_window, main_window.acquisition_tab)
