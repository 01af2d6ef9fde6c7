"""The Fusion tab's comparison at equal bandwidth: every output's 1-sigma, ARW and bias-instability
levels, turntable RMS and bandwidth (``FusionResult.metrics``), as the core computed them, shown in the
display unit of :meth:`ComparisonTable.set_units` (the levels in SI with rad/s). A level the core left
None shows "—" with its reason (``OutputMetrics.note``) as the cell's tooltip."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHeaderView, QTableWidget

from vgyro_gui.core.display_units import coefficient_unit, rate_scale
from vgyro_gui.core.fusion.metrics import OutputMetrics
from vgyro_gui.core.fusion.pipeline import FusionResult
from vgyro_gui.gui.fusion.cell_warnings import doubt_warning, lag_warning, table_item
from vgyro_gui.gui.fusion.digits import UNKNOWN_DIGITS, with_uncertainty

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


def _fmt(value: float | None, digits: int = 4, factor: float = 1.0) -> str:
    return "—" if value is None else f"{value * factor:.{digits}g}"


def _factors(units: str) -> tuple[tuple[str, str, str], tuple[float, float, float]]:
    """``((rate, ARW, BI) units, their factors from deg/s, deg/√h, deg/h)`` for the display unit."""
    arw_unit, arw = coefficient_unit("angle_random_walk", units, "deg/√h")
    bi_unit, bi = coefficient_unit("bias_instability", units, "deg/h")
    return (units, arw_unit, bi_unit), (rate_scale(units), arw, bi)


def columns(units: str = "deg/s") -> tuple[str, ...]:
    """The headers with the display unit ``units``."""
    (rate, arw, bi), _ = _factors(units)
    return ("output", f"1σ ({rate})", f"ARW ({arw})", f"BI level ({bi})", f"turntable RMS ({rate})",
            "bandwidth (Hz)")  # fmt: skip


#: the headers in deg/s (the report's)
COLUMNS = columns()
#: the columns of the 1-sigma (flagged when doubtful) and of the turntable RMS (flagged when the
#: output lags), :mod:`.cell_warnings`
STD_COLUMN, RMS_COLUMN = 1, 4
#: the level columns: "—" with the core's reason as the tooltip when a level was not read
ARW_COLUMN, BI_COLUMN = 2, 3


def comparison_rows(r: FusionResult, units: str = "deg/s") -> list[list[str]]:
    """The table's text, row by row, in the display unit ``units``: the 1-sigma to two significant
    digits of its standard error, the levels, RMS and bandwidth (whose uncertainty the result does
    not carry) to :data:`~.digits.UNKNOWN_DIGITS`; a level the core did not read is "—"."""
    _, (rate, arw, bi) = _factors(units)
    return [
        [LABELS.get(key, key), with_uncertainty(m.std * rate, m.std_rel_error),
         _fmt(m.arw_deg_rh, UNKNOWN_DIGITS, arw), _fmt(m.bi_deg_h, UNKNOWN_DIGITS, bi),
         _fmt(m.dynamic_rms, UNKNOWN_DIGITS, rate), _fmt(m.bandwidth_hz, UNKNOWN_DIGITS)]
        for key, m in r.metrics.items()
    ]  # fmt: skip


def level_note(m: OutputMetrics, column: int) -> str | None:
    """Why a level cell (ARW or BI column) is "—": the output's ``note`` (the core's reason), or
    None when the level was read."""
    value = {ARW_COLUMN: m.arw_deg_rh, BI_COLUMN: m.bi_deg_h}.get(column, 0.0)
    if value is not None:
        return None
    return m.note or "not read on this output's Allan curve"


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
        self.units = "deg/s"
        self._result: FusionResult | None = None
        self.setToolTip(
            "ARW level: σ(τ)√τ at the shortest τ ≥ max(1 s, 1/bandwidth) where the output's curve is\n"
            'white; BI level: the curve\'s minimum / 0.664 at a real minimum. "—": not read there (the\n'
            "cell's tooltip says why). See docs/fusion.md."
        )

    def set_units(self, units: str) -> None:
        """Show the headers and the last run's numbers in the display unit ``units``."""
        self.units = units
        self.setHorizontalHeaderLabels(columns(units))
        if self._result is not None:
            self.show_result(self._result)

    def show_result(self, r: FusionResult) -> None:
        """Fill the table from a finished run."""
        self._result = r
        rows = comparison_rows(r, self.units)
        self.setRowCount(len(rows))
        for row, (key, cells) in enumerate(zip(r.metrics, rows)):
            # every output here but the plain mean is filtered to the bandwidth: it may lag
            m = r.metrics[key]
            warnings = {
                STD_COLUMN: doubt_warning(m),
                RMS_COLUMN: None if key == "mean" else lag_warning(r, m.dynamic_rms, self.units),
            }
            for col, text in enumerate(cells):
                item = table_item(text, warnings.get(col))
                note = level_note(m, col)
                if note is not None:
                    item.setToolTip(f"No level: {note}")
                item.setTextAlignment((Qt.AlignLeft if col == 0 else Qt.AlignRight) | Qt.AlignVCenter)
                self.setItem(row, col, item)

    def shown_rows(self) -> list[list[str]]:
        """The table's text as the user reads it."""
        return [[self.item(r, c).text() for c in range(self.columnCount())] for r in range(self.rowCount())]
