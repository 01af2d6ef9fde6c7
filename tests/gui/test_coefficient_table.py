"""The coefficient table: as high as its rows whenever they change, and its units (deg or SI)."""

from __future__ import annotations

import pytest
from PySide6.QtWidgets import QVBoxLayout, QWidget

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient
from vgyro_gui.gui.widgets.coefficient_table import CoefficientTable

GYROS = ("gyro1", "gyro2", "gyro3")


def _fill(table: CoefficientTable, warning: str | None) -> None:
    for g in GYROS:
        for t in TERMS:
            c = Coefficient(9.96e-4 * (1 + TERMS.index(t)), 7e-6, None, TERM_INFO[t].unit)
            table.set_cell(g, t, c, "a note", True, warning)


def _all_rows_visible(table: CoefficientTable) -> bool:
    last = table.rowCount() - 1
    return (
        not table.verticalScrollBar().isVisible()
        and table.rowViewportPosition(last) + table.rowHeight(last) <= table.viewport().height()
    )


@pytest.fixture
def holder(qtbot):
    """A narrow window (long cells wrap onto a second line) with the table in it, not yet shown."""
    window = QWidget()
    qtbot.addWidget(window)
    table = CoefficientTable()
    QVBoxLayout(window).addWidget(table)
    table.set_gyros(GYROS)
    window.resize(430, 400)
    return window, table


def test_rows_filled_while_hidden_are_all_visible_once_shown(qtbot, holder):
    window, table = holder
    _fill(table, "a fit of two points")  # ⚠ cells, wrapped at this width: taller rows
    window.show()
    qtbot.waitExposed(window)
    qtbot.waitUntil(lambda: _all_rows_visible(table), timeout=2000)
    assert max(table.rowHeight(r) for r in range(3)) > table.verticalHeader().defaultSectionSize()
    window.resize(1200, 400)  # wider: one line a cell again, and the table shrinks to fit
    qtbot.waitUntil(lambda: table.height() == table.fitting_height(), timeout=2000)
    assert _all_rows_visible(table)


def test_rad_s_shows_si_coefficients_and_keeps_the_customary_ones(qtbot, holder):
    window, table = holder
    n = Coefficient(0.408, 0.010, None, "deg/h^0.5")
    table.set_cell("gyro1", "angle_random_walk", n, "note", True)
    column = TERMS.index("angle_random_walk")
    assert table.horizontalHeaderItem(column).text() == "N [deg/√h]"
    assert table.text("gyro1", "angle_random_walk") == "0.408 ± 0.010"
    table.set_units("rad/s")
    assert table.horizontalHeaderItem(column).text() == "N [rad/√s]"
    assert [table.horizontalHeaderItem(c).text() for c in range(5)] == [
        "Q [rad]", "N [rad/√s]", "B [rad/s]", "K [rad/s^1.5]", "R [rad/s²]",
    ]  # fmt: skip
    # 0.408 deg/h^0.5 x (pi/180)/60 = 1.1868e-4 rad/s^0.5; 0.010 -> 2.909e-6 (plain digits, no "(...)e-4")
    assert table.text("gyro1", "angle_random_walk") == "0.0001187 ± 0.0000029"
    assert table.coefficient("gyro1", "angle_random_walk") is n  # kept in the customary unit
    table.set_units("deg/s")
    assert table.text("gyro1", "angle_random_walk") == "0.408 ± 0.010"


def test_cells_set_together_show_each_and_measure_the_rows_once(qtbot, holder, monkeypatch):
    """A live analysis of 24 gyros sets 120 cells: the rows are measured once, not after each cell."""
    window, table = holder
    window.show()
    qtbot.waitExposed(window)
    measured = []
    fitting_height = CoefficientTable.fitting_height
    monkeypatch.setattr(CoefficientTable, "fitting_height", lambda t: measured.append(1) or fitting_height(t))
    cells = [
        (g, t, Coefficient(1e-3 * (1 + k), 1e-5, None, TERM_INFO[t].unit), "note", k % 2 == 1, None)
        for k, (g, t) in enumerate((g, t) for g in GYROS for t in TERMS)
    ]
    table.set_cells(cells)
    assert len(measured) == 1
    assert table.text("gyro3", "rate_ramp") == "0.015000 ± 0.000010"
    assert table.item(2, TERMS.index("rate_ramp")).font().italic()  # k = 14: not fitted, greyed
    assert _all_rows_visible(table)
