"""The Fusion tab's tables: units on every number column, a lagging VG flagged with the reason, and
Copy / Ctrl+C giving tab-separated text with headers."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QGuiApplication
from PySide6.QtWidgets import QTableWidgetSelectionRange

from tests.gui.fusion_helpers import fused_tab
from vgyro_gui.core.fusion.diagnosis import LAG_FACTOR
from vgyro_gui.gui.fusion.comparison_table import RMS_COLUMN
from vgyro_gui.gui.fusion.results import COLUMNS


def test_a_lagging_vg_is_flagged_and_the_tables_copy(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    table = tab.results.table
    assert COLUMNS[-1] == "turntable RMS (deg/s)"
    d = tab.last_run.dynamic
    best = min(d.single_rms)
    # the sample's default omega step lags on the turntable by far (the "Why:" line says so too)
    assert d.vg1_rms > LAG_FACTOR * best and d.vg2_rms > LAG_FACTOR * best
    rms_col = len(COLUMNS) - 1
    for row in range(table.rowCount()):
        label, item = table.item(row, 0).text(), table.item(row, rms_col)
        if label.startswith("VG"):
            assert item.text().endswith("⚠")
            assert "lags" in item.toolTip() and "Raise the bandwidth" in item.toolTip()
            assert item.background().color().name() == "#fff1c2"
        else:
            assert "⚠" not in item.text() and not item.toolTip()
    comparison = tab.results.comparison  # at equal bandwidth: every filtered output may lag too
    for row, (key, m) in enumerate(tab.last_run.metrics.items()):
        item = comparison.item(row, RMS_COLUMN)
        lags = key != "mean" and m.dynamic_rms is not None and m.dynamic_rms > LAG_FACTOR * best
        assert item.text().endswith("⚠") == lags and ("lags" in item.toolTip()) == lags
    assert comparison.item(0, RMS_COLUMN).toolTip() == ""  # the plain mean (unfiltered) does not lag
    assert any(comparison.item(r, RMS_COLUMN).text().endswith("⚠") for r in range(comparison.rowCount()))

    QGuiApplication.clipboard().clear()
    tab.activateWindow()
    qtbot.waitActive(tab)  # shortcuts go to the active window only
    table.setFocus()
    table.clearSelection()
    qtbot.keyClick(table, Qt.Key_C, Qt.ControlModifier)
    lines = QGuiApplication.clipboard().text().splitlines()
    assert lines[0].split("\t") == list(COLUMNS)
    assert len(lines) == table.rowCount() + 1
    assert lines[-1].split("\t")[0] == "VG2 (ARMA)"

    table.setRangeSelected(QTableWidgetSelectionRange(1, 1, 1, 2), True)  # row 2, two columns
    [copy, whole] = table.actions()
    copy.trigger()
    assert QGuiApplication.clipboard().text().splitlines() == [
        "1σ (deg/s)\t1σ / mean's",
        f"{table.item(1, 1).text()}\t{table.item(1, 2).text()}",
    ]
    whole.trigger()
    assert len(QGuiApplication.clipboard().text().splitlines()) == table.rowCount() + 1

    terms = tab.params.terms_table  # a table with row titles: they come first
    terms.clearSelection()
    terms.actions()[0].trigger()
    first, gyro1 = QGuiApplication.clipboard().text().splitlines()[:2]
    assert first.split("\t")[0] == "" and gyro1.split("\t")[0] == "gyro1"
