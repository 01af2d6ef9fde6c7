"""The Fusion tab's terms table, filled while the tab is hidden, shows every row once shown: rows wrap
at the width they then have (a "≤ 193 (2σ bound)" cell takes two lines) and the table grows with them
(gyro3's row was cut)."""

from __future__ import annotations

from allan_helpers import ANALYSIS_TIMEOUT_MS


def _fits(table) -> bool:
    header = max(table.horizontalHeader().height(), table.horizontalHeader().sizeHint().height())
    rows = sum(table.rowHeight(r) for r in range(table.rowCount()))
    return table.rowCount() == 3 and table.height() >= header + rows and table.viewport().height() >= rows


def test_rows_filled_behind_another_tab_all_show(qtbot, main_window):
    main_window.show_tab("allan")
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.workspace.noise_terms is not None, timeout=ANALYSIS_TIMEOUT_MS)
    table = main_window.fusion_tab.params.terms_table
    qtbot.waitUntil(lambda: table.rowCount() == 3, timeout=ANALYSIS_TIMEOUT_MS)
    main_window.show_tab("fusion")
    # every row as tall as its text needs at the width it has (the bound's words wrap, not elided)
    qtbot.waitUntil(
        lambda: all(table.rowHeight(r) >= table.sizeHintForRow(r) for r in range(3)), timeout=5000
    )
    qtbot.waitUntil(lambda: _fits(table), timeout=5000)
    assert any("bound" in table.item(r, c).text() for r in range(3) for c in range(table.columnCount()))
