"""The Fusion tab's board page: an array board fused per board axis, the three axes side by side.

One column per board axis (x, y, z: the first IMU's frame), one row per figure of that axis's
:class:`~vgyro_gui.core.array.fusion.AxisFusion`: VG1's and VG2's 1-sigma (to two significant digits
of their standard error, :mod:`~vgyro_gui.gui.fusion.digits`), the ratio VG1/VG2 in words, the best
and the median IMU through the comparison's low-pass at the VGs' bandwidth (``single_lowpass_std``),
the plain mean low-passed there, and VG2 against the best IMU in words. Rates in the display unit of
:meth:`BoardTable.set_units`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHeaderView, QTableWidget, QTableWidgetItem

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.gui.fusion.digits import UNKNOWN_DIGITS, ratio_words, with_uncertainty

#: the rows, top to bottom
ROWS = (
    "IMUs",
    "VG1 1σ",
    "VG2 1σ",
    "VG2 vs VG1",
    "best IMU, low-passed 1σ",
    "median IMU, low-passed 1σ",
    "plain mean, low-passed 1σ",
    "VG2 vs best IMU",
    "bandwidth (Hz)",
)


def _error(result, key: str) -> float:
    m = result.metrics.get(key)
    return math.nan if m is None else m.std_rel_error


def axis_column(axis, units: str = "deg/s") -> list[str]:
    """The texts of one board axis (an ``AxisFusion``) for :data:`ROWS`, rates in ``units``."""
    r, scale = axis.result, rate_scale(units)
    singles = np.asarray(axis.single_lowpass_std, dtype=float)
    known = singles[np.isfinite(singles)]
    best = float(known.min()) if known.size else math.nan
    median = float(np.median(known)) if known.size else math.nan
    mean_lp = r.metrics.get("mean_lowpass")
    lowpass_error = _error(r, "mean_lowpass")  # the same bandwidth and samples as each IMU's low-pass
    return [
        str(len(r.names)),
        with_uncertainty(r.vg1_std * scale, _error(r, "vg1")),
        with_uncertainty(r.vg2_std * scale, _error(r, "vg2")),
        ratio_words(r.ratio),
        with_uncertainty(best * scale, lowpass_error),
        with_uncertainty(median * scale, lowpass_error),
        "—" if mean_lp is None else with_uncertainty(mean_lp.std * scale, lowpass_error),
        ratio_words(best / r.vg2_std) if r.vg2_std > 0 and math.isfinite(best) else "—",
        f"{r.bandwidth_hz:.{UNKNOWN_DIGITS}g}" if math.isfinite(r.bandwidth_hz) else "—",
    ]


class BoardTable(QTableWidget):
    """The board's axes side by side (see the module docstring); empty until a board is fused."""

    def __init__(self) -> None:
        super().__init__(len(ROWS), 0)
        self.setVerticalHeaderLabels(list(ROWS))
        self.setEditTriggers(QTableWidget.NoEditTriggers)
        # columns as wide as their numbers (a scroll bar on a narrow pane), never elided
        self.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.setTextElideMode(Qt.ElideNone)
        self.verticalHeader().setDefaultSectionSize(22)
        self.units = "deg/s"
        self._axes: tuple = ()
        self.setToolTip(
            "Each board axis fused from every IMU's gyro on it (mapped into the first IMU's frame).\n"
            "Low-passed: one IMU (or the plain mean) through the first-order low-pass at the VGs'\n"
            "bandwidth, the fair comparison; rates in the tab's units."
        )

    def set_units(self, units: str) -> None:
        """Show the axes in the display unit ``units``."""
        self.units = units
        self.show_axes(self._axes)

    def show_axes(self, axes: Sequence) -> None:
        """Fill one column per ``AxisFusion`` (none: empty)."""
        self._axes = tuple(axes)
        self.setColumnCount(len(self._axes))
        self.setHorizontalHeaderLabels([f"{a.axis} ({self.units})" for a in self._axes])
        for col, axis in enumerate(self._axes):
            for row, text in enumerate(axis_column(axis, self.units)):
                item = QTableWidgetItem(text)
                item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
                if row == 0:  # the gyros each IMU gives this axis (signed: upside down)
                    item.setToolTip(", ".join(axis.result.names))
                self.setItem(row, col, item)

    def shown_rows(self) -> list[list[str]]:
        """The table's text, row by row, as the user reads it."""
        return [[self.item(r, c).text() for c in range(self.columnCount())] for r in range(self.rowCount())]
