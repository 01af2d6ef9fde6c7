"""The Fusion tab's comparison at equal bandwidth: every output's 1-sigma, ARW and bias-instability
levels, turntable RMS and bandwidth (``FusionResult.metrics``), as the core computed them."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHeaderView, QTableWidget, QTableWidgetItem

from vgyro_gui.core.fusion.pipeline import FusionResult

COLUMNS = ("output", "1σ (deg/s)", "ARW (deg/√h)", "BI level (deg/h)", "turntable RMS (deg/s)",
           "bandwidth (Hz)")  # fmt: skip
#: row labels of the metrics' keys
LABELS = {
    "mean": "plain mean (unfiltered)",
    "vg1": "VG1 (conventional)",
    "vg2": "VG2 (ARMA)",
    "mean_lowpass": "plain mean, low-passed",
    "weighted_mean_lowpass": "weighted mean, low-passed",
    "full_model": "full-model VG (Gauss-Markov B)",
    "vg1_smoothed": "VG1, RTS-smoothed",
    "vg2_smoothed": "VG2, RTS-smoothed",
}


def _fmt(value: float | None, digits: int = 4) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def comparison_rows(r: FusionResult) -> list[list[str]]:
    """The table's text, row by row."""
    return [
        [LABELS.get(key, key), _fmt(m.std, 5), _fmt(m.arw_deg_rh), _fmt(m.bi_deg_h), _fmt(m.dynamic_rms),
         _fmt(m.bandwidth_hz)]
        for key, m in r.metrics.items()
    ]  # fmt: skip


class ComparisonTable(QTableWidget):
    """Every output's figures at the run's bandwidth."""

    def __init__(self) -> None:
        super().__init__(0, len(COLUMNS))
        self.setHorizontalHeaderLabels(COLUMNS)
        self.verticalHeader().setVisible(False)
        self.verticalHeader().setDefaultSectionSize(22)
        self.setEditTriggers(QTableWidget.NoEditTriggers)
        # columns as wide as their numbers (a horizontal scroll bar when the pane is narrow), never elided
        self.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.horizontalHeader().setStretchLastSection(True)
        self.setToolTip(
            "ARW level: σ(τ)√τ at τ ≥ max(1 s, 1/bandwidth); BI level: the curve's minimum / 0.664\n"
            "(an upper bound where the curve still falls). See docs/fusion.md."
        )

    def show_result(self, r: FusionResult) -> None:
        """Fill the table from a finished run."""
        rows = comparison_rows(r)
        self.setRowCount(len(rows))
        for row, cells in enumerate(rows):
            for col, text in enumerate(cells):
                item = QTableWidgetItem(text)
                item.setTextAlignment((Qt.AlignLeft if col == 0 else Qt.AlignRight) | Qt.AlignVCenter)
                self.setItem(row, col, item)

    def shown_rows(self) -> list[list[str]]:
        """The table's text as the user reads it."""
        return [[self.item(r, c).text() for c in range(self.columnCount())] for r in range(self.rowCount())]
