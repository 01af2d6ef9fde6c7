"""A table of IEEE Std 952 coefficients: one row per gyro, one column per term, value ± 1-sigma.

The cells keep the coefficients in their customary units (Q deg, N deg/h^0.5, B deg/h, K deg/h^1.5,
R deg/h^2) and show them in those, or in SI (rad, rad/s^0.5, ...) when the display unit is rad/s
(:meth:`CoefficientTable.set_units`, :mod:`vgyro_gui.core.display_units`). With an acceleration
display unit (m/s^2, mg, ug) the rows are accelerometer axes: the cells keep the analysis's
coefficients (fitted on m/s^2 as a gyro's on deg/s) and show them in IEEE Std 1293 names and units,
Q m/s, N (velocity random walk) m/s/h^0.5, B mg, K m/s/h^1.5, R m/s/h^2
(:data:`~vgyro_gui.core.channel_kinds.ACCELEROMETER`). The table is as high as
its rows, whatever they hold and whenever they change (a row with a ⚠ may grow), so no gyro hides
behind a scroll bar.
"""

from __future__ import annotations

from collections.abc import Iterable

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QColor, QFont
from PySide6.QtWidgets import QAbstractItemView, QHeaderView, QTableWidget, QTableWidgetItem

from vgyro_gui.core.channel_kinds import ACCELERATION_SCALE, ACCELEROMETER, GYRO, ChannelKind
from vgyro_gui.core.display_units import display_coefficient
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient
from vgyro_gui.io.results import format_coefficient

#: how the units read in a header
PRETTY_UNIT = {
    "deg": "deg",
    "deg/h^0.5": "deg/√h",
    "deg/h": "deg/h",
    "deg/h^1.5": "deg/h^1.5",
    "deg/h^2": "deg/h²",
    "rad": "rad",
    "rad/s^0.5": "rad/√s",
    "rad/s": "rad/s",
    "rad/s^1.5": "rad/s^1.5",
    "rad/s^2": "rad/s²",
    "m/s/h^0.5": "m/s/√h",
    "m/s/h^2": "m/s/h²",
}
#: appended to a coefficient whose fit is doubtful
WARNING_MARK = "⚠"
#: the role under which each cell keeps its Coefficient (customary unit)
COEFFICIENT_ROLE = Qt.UserRole + 1
#: the role under which each cell keeps its warning (or None)
_WARNING_ROLE = Qt.UserRole + 2


class CoefficientTable(QTableWidget):
    """Coefficients of each gyro; each cell keeps its :class:`Coefficient` under :data:`COEFFICIENT_ROLE`.

    Parameters
    ----------
    units : the display unit, ``"deg/s"`` or ``"deg/h"`` (customary coefficient units) or ``"rad/s"`` (SI);
        ``"m/s^2"``, ``"mg"`` or ``"ug"``: accelerometer rows (:attr:`kind`).
    """

    def __init__(self, parent=None, units: str = "deg/h") -> None:
        super().__init__(0, len(TERMS), parent)
        for col, name in enumerate(TERMS):
            self.setHorizontalHeaderItem(col, QTableWidgetItem())
            self.horizontalHeaderItem(col).setToolTip(name.replace("_", " "))
        self.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.verticalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.verticalHeader().sectionResized.connect(lambda *_: self._fit_height())
        self.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.setSelectionMode(QAbstractItemView.ContiguousSelection)
        self.setAlternatingRowColors(True)
        self._names: list[str] = []
        self._fitting = False  # _fit_height (or set_cells) resizes rows, which signals sectionResized again
        self.units = units
        self.set_units(units)

    def set_gyros(self, names: list[str] | tuple[str, ...]) -> None:
        """One empty row per gyro."""
        self._names = list(names)
        self.setRowCount(len(self._names))
        self.setVerticalHeaderLabels(self._names)
        for row in range(len(self._names)):
            for col in range(len(TERMS)):
                self.setItem(row, col, QTableWidgetItem("—"))
        self._fit_height()

    @property
    def kind(self) -> ChannelKind:
        """What the rows are: gyros, or accelerometer axes (an acceleration display unit)."""
        return ACCELEROMETER if self.units in ACCELERATION_SCALE else GYRO

    def set_units(self, units: str) -> None:
        """Show the coefficients in the units of the display unit ``units`` (headers and cells)."""
        self.units = units
        for col, term in enumerate(TERMS):
            info = TERM_INFO[term]
            unit = self._shown(term, Coefficient(None, None, None, info.unit)).unit
            self.horizontalHeaderItem(col).setText(f"{info.symbol} [{PRETTY_UNIT.get(unit, unit)}]")
        for row in range(self.rowCount()):
            for col in range(len(TERMS)):
                if (item := self.item(row, col)) is not None:
                    self._render(item, TERMS[col])
        self._fit_height()

    def _shown(self, term: str, c: Coefficient) -> Coefficient:
        """``c`` (the analysis's unit) as shown: an accelerometer's in its unit, a gyro's per the unit."""
        if self.kind is ACCELEROMETER:
            return ACCELEROMETER.coefficient(term, c)
        return display_coefficient(term, c, self.units)

    def _render(self, item: QTableWidgetItem, term: str) -> None:
        coefficient = item.data(COEFFICIENT_ROLE)
        shown = None if coefficient is None else self._shown(term, coefficient)
        text = format_coefficient(shown)
        item.setText(f"{text} {WARNING_MARK}" if item.data(_WARNING_ROLE) else text)

    def fitting_height(self) -> int:
        """Pixels that show every row and the header without a scroll bar."""
        self.resizeRowsToContents()
        rows = sum(self.rowHeight(r) for r in range(self.rowCount())) or 24
        header = max(self.horizontalHeader().height(), self.horizontalHeader().sizeHint().height())
        return rows + header + 2 * self.frameWidth() + 4

    def _fit_height(self) -> None:
        if self._fitting:
            return
        self._fitting = True
        try:
            height = self.fitting_height()
            if height != self.minimumHeight() or height != self.maximumHeight():
                self.setFixedHeight(height)
        finally:
            self._fitting = False

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        """Rows laid out while hidden are measured again now that the table shows."""
        super().showEvent(event)
        self._fit_height()

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt API
        """A new width wraps the cells anew: measure the rows once the columns have their width."""
        super().resizeEvent(event)
        if event.size().width() != event.oldSize().width():
            QTimer.singleShot(0, self, self._fit_height)

    def set_cell(
        self,
        gyro: str,
        term: str,
        coefficient: Coefficient | None,
        note: str,
        fitted: bool,
        warning: str | None = None,
    ) -> None:
        """Show one coefficient (in its customary unit); ``note`` becomes the tooltip, ``fitted``
        False greys the cell. A ``warning`` marks the cell with :data:`WARNING_MARK` and heads the tooltip.
        """
        self.set_cells([(gyro, term, coefficient, note, fitted, warning)])

    def set_cells(self, cells: Iterable[tuple[str, str, Coefficient | None, str, bool, str | None]]) -> None:
        """:meth:`set_cell` for each ``(gyro, term, coefficient, note, fitted, warning)`` of ``cells``,
        with the table's height fitted once after them all (a fit measures every row: per cell, a
        live analysis of 24 gyros measured 120 x 24 rows)."""
        self._fitting = True  # a cell's new text resizes its row, which would fit the height at once
        try:
            self._set_items(cells)
        finally:
            self._fitting = False
        self._fit_height()

    def _set_items(self, cells) -> None:
        for gyro, term, coefficient, note, fitted, warning in cells:
            item = self.item(self._names.index(gyro), TERMS.index(term))
            item.setData(COEFFICIENT_ROLE, coefficient)
            item.setData(_WARNING_ROLE, warning)
            self._render(item, term)
            item.setToolTip(f"{warning}\n{note}" if warning else note)
            item.setTextAlignment(Qt.AlignCenter)
            font = QFont(item.font())
            font.setItalic(not fitted)
            item.setFont(font)
            item.setForeground(QColor("#b35c00" if warning else "#202020" if fitted else "#8a8a8a"))

    def coefficient(self, gyro: str, term: str) -> Coefficient | None:
        """The coefficient of ``gyro`` and ``term`` in its customary unit (``None``: nothing fitted)."""
        return self.item(self._names.index(gyro), TERMS.index(term)).data(COEFFICIENT_ROLE)

    def warning(self, gyro: str, term: str) -> str | None:
        """The warning of ``gyro``'s ``term`` cell (the one its ⚠ stands for), or None."""
        return self.item(self._names.index(gyro), TERMS.index(term)).data(_WARNING_ROLE)

    def text(self, gyro: str, term: str) -> str:
        return self.item(self._names.index(gyro), TERMS.index(term)).text()
