"""A table of IEEE Std 952 coefficients: one row per gyro, one column per term, value ± 1-sigma."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QFont
from PySide6.QtWidgets import QAbstractItemView, QHeaderView, QTableWidget, QTableWidgetItem

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient
from vgyro_gui.io.results import format_coefficient

#: how the customary units read in a header
PRETTY_UNIT = {
    "deg": "deg",
    "deg/h^0.5": "deg/√h",
    "deg/h": "deg/h",
    "deg/h^1.5": "deg/h^1.5",
    "deg/h^2": "deg/h²",
}
#: appended to a coefficient whose fit is doubtful
WARNING_MARK = "⚠"
#: the role under which each cell keeps its Coefficient
COEFFICIENT_ROLE = Qt.UserRole + 1


class CoefficientTable(QTableWidget):
    """Coefficients of each gyro; each cell keeps its :class:`Coefficient` under :data:`COEFFICIENT_ROLE`."""

    def __init__(self, parent=None) -> None:
        super().__init__(0, len(TERMS), parent)
        self.setHorizontalHeaderLabels(
            [
                f"{TERM_INFO[t].symbol} [{PRETTY_UNIT.get(TERM_INFO[t].unit, TERM_INFO[t].unit)}]"
                for t in TERMS
            ]
        )
        for col, name in enumerate(TERMS):
            self.horizontalHeaderItem(col).setToolTip(name.replace("_", " "))
        self.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.verticalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.setSelectionMode(QAbstractItemView.ContiguousSelection)
        self.setAlternatingRowColors(True)
        self._names: list[str] = []

    def set_gyros(self, names: list[str] | tuple[str, ...]) -> None:
        """One empty row per gyro."""
        self._names = list(names)
        self.setRowCount(len(self._names))
        self.setVerticalHeaderLabels(self._names)
        for row in range(len(self._names)):
            for col in range(len(TERMS)):
                self.setItem(row, col, QTableWidgetItem("—"))
        self.setFixedHeight(self._fitting_height())

    def _fitting_height(self) -> int:
        rows = sum(self.rowHeight(r) for r in range(self.rowCount())) or 24
        return rows + self.horizontalHeader().height() + 2 * self.frameWidth() + 4

    def set_cell(
        self,
        gyro: str,
        term: str,
        coefficient: Coefficient | None,
        note: str,
        fitted: bool,
        warning: str | None = None,
    ) -> None:
        """Show one coefficient; ``note`` becomes the tooltip, ``fitted`` False greys the cell.

        A ``warning`` marks the cell with :data:`WARNING_MARK` and heads the tooltip.
        """
        item = self.item(self._names.index(gyro), TERMS.index(term))
        text = format_coefficient(coefficient)
        item.setText(f"{text} {WARNING_MARK}" if warning else text)
        item.setData(COEFFICIENT_ROLE, coefficient)
        item.setToolTip(f"{warning}\n{note}" if warning else note)
        item.setTextAlignment(Qt.AlignCenter)
        font = QFont(item.font())
        font.setItalic(not fitted)
        item.setFont(font)
        item.setForeground(QColor("#b35c00" if warning else "#202020" if fitted else "#8a8a8a"))

    def coefficient(self, gyro: str, term: str) -> Coefficient | None:
        """The coefficient shown for ``gyro`` and ``term`` (``None`` when nothing is fitted)."""
        return self.item(self._names.index(gyro), TERMS.index(term)).data(COEFFICIENT_ROLE)

    def text(self, gyro: str, term: str) -> str:
        return self.item(self._names.index(gyro), TERMS.index(term)).text()
