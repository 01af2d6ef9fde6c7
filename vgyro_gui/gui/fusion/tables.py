"""The Fusion tab's two editable tables: each gyro's noise terms and the correlation rho between gyros.

Each is a group box with a line saying where the values came from, the table, and one button (Reset
the terms, Recompute rho). The boxes show the values they are given and return them as edited; the
numbers are shown to :func:`shown` digits, and an untouched cell gives back the full-precision value.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QGroupBox,
    QHeaderView,
    QLabel,
    QPushButton,
    QSizePolicy,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.fusion.pipeline import GyroTermsUsed

#: columns of the terms table: (header, GyroTermsUsed field, source key)
TERM_COLUMNS = (("N  deg/√h", "N_deg_rh", "N"), ("K  deg/h^1.5", "K_deg_h15", "K"), ("Q  deg", "Q_deg", "Q"))
#: the terms table's header tooltip: an input, in the customary units whatever the display unit
TERMS_UNITS_TIP = (
    "The filters' input, in the customary IEEE Std 952 units (N deg/√h, K deg/h^1.5, Q deg)\n"
    "whatever the tab's Units choice (that one only changes the results shown)"
)
RHO_COMPUTED = "computed from the detrended drift (as in the paper's Table 2)"
RHO_EDITED = "edited by you (Recompute restores the data's values)"


def shown(value: float | None) -> str:
    """A table cell's text: 5 significant digits, "—" for None."""
    return "—" if value is None else f"{value:.5g}"


def _number_item(value: float | None, editable: bool = True) -> QTableWidgetItem:
    item = QTableWidgetItem(shown(value))
    item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
    if not editable:
        item.setFlags(item.flags() & ~Qt.ItemIsEditable)
    return item


class _TableBox(QGroupBox):
    """A titled box: the source line, a table as tall as its rows, a button at the right.

    ``edited`` fires when the user changes a cell (not while the box fills the table itself).
    """

    edited = Signal()

    def __init__(
        self, title: str, source: str, button: str, button_tip: str, parent: QWidget | None = None
    ) -> None:
        super().__init__(title, parent)
        self.source = QLabel(source)
        self.source.setWordWrap(True)
        self.table = QTableWidget(0, 0)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.table.verticalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.table.setVerticalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.table.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.table.setSizePolicy(QSizePolicy.Preferred, QSizePolicy.Fixed)
        self.table.itemChanged.connect(self._on_item_changed)
        self.button = QPushButton(button)
        self.button.setToolTip(button_tip)
        self._filling = False
        layout = QVBoxLayout(self)
        layout.addWidget(self.source)
        layout.addWidget(self.table)
        layout.addWidget(self.button, alignment=Qt.AlignRight)

    def _fill(self, rows: Sequence[str], columns: Sequence[str], items: list[list[QTableWidgetItem]]) -> None:
        """Replace the table's contents (no ``edited``) and fit its height to the rows."""
        self._filling = True
        table = self.table
        table.setRowCount(len(rows))
        table.setColumnCount(len(columns))
        table.setHorizontalHeaderLabels(list(columns))
        table.setVerticalHeaderLabels(list(rows))
        for r, row in enumerate(items):
            for c, item in enumerate(row):
                table.setItem(r, c, item)
        height = table.horizontalHeader().height() + 2 * table.frameWidth()
        table.setFixedHeight(height + sum(table.rowHeight(r) for r in range(table.rowCount())))
        self._filling = False

    def _on_item_changed(self, item: QTableWidgetItem) -> None:
        if self._filling:
            return
        self._filling = True
        self._mark_edit(item)
        self._filling = False
        self.edited.emit()

    def _mark_edit(self, item: QTableWidgetItem) -> None:
        """Show that ``item`` was edited (called with the box filling, so it may change cells)."""


class TermsBox(_TableBox):
    """Each gyro's N, K, Q as the run will use them; Reset puts back the values given."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(
            "Noise terms per gyro",
            "no recording",
            "Reset",
            "Put back the terms given (from the Allan tab, or estimated): your edits are discarded",
            parent,
        )
        self.table.setToolTip(
            "N angle random walk, K rate random walk, Q quantization of each gyro, as the filters use\n"
            "them; double-click a cell to edit it (edited cells are bold)"
        )
        self._base: tuple[GyroTermsUsed, ...] = ()
        self.table.setColumnCount(len(TERM_COLUMNS))
        self.table.setHorizontalHeaderLabels([c[0] for c in TERM_COLUMNS])
        for col in range(len(TERM_COLUMNS)):
            self.table.horizontalHeaderItem(col).setToolTip(TERMS_UNITS_TIP)
        self.button.clicked.connect(self._reset)

    def set_terms(self, terms: Sequence[GyroTermsUsed], source: str) -> None:
        """Show ``terms`` (this discards edits) and where they came from."""
        self._base = tuple(terms)
        self.source.setText(source)
        self._show_base()

    def has_terms(self) -> bool:
        return bool(self._base)

    def edited_terms(self) -> tuple[GyroTermsUsed, ...]:
        """The terms as shown; a changed value's source becomes "edited". Raises ValueError on a cell
        that is not a number (> 0 for N, >= 0 for K and Q)."""
        out = []
        for row, base in enumerate(self._base):
            values, sources = {}, dict(base.sources)
            for col, (header, attr, key) in enumerate(TERM_COLUMNS):
                text = self.table.item(row, col).text().strip()
                old = getattr(base, attr)
                if text == shown(old):  # untouched: keep the full-precision value
                    new = old
                elif text in ("", "—"):
                    new = None if key == "Q" else old
                else:
                    new = float(text.replace(",", "."))
                    if not np.isfinite(new) or new < 0 or (key == "N" and new <= 0):
                        raise ValueError(f"{base.name} {header.split()[0]}: {text} must be a number > 0")
                if new != old:
                    sources[key] = "edited"
                values[attr] = new
            out.append(replace(base, **values, sources=sources))
        return tuple(out)

    def apply_edits(self, terms: Sequence[dict]) -> None:
        """Type in the values a saved session marked "edited" (dicts of :class:`GyroTermsUsed`'s fields,
        gyros by name)."""
        rows = {t.name: row for row, t in enumerate(self._base)}
        for saved in terms:
            row = rows.get(saved["name"])
            for col, (_, attr, key) in enumerate(TERM_COLUMNS):
                if row is not None and saved["sources"].get(key) == "edited":
                    value = saved[attr]
                    self.table.item(row, col).setText("—" if value is None else f"{value:.12g}")

    def _show_base(self) -> None:
        items = []
        for t in self._base:
            row = []
            for _, attr, key in TERM_COLUMNS:
                item = _number_item(getattr(t, attr))
                item.setToolTip(f"{t.name} {key}: {t.sources.get(key, '')}")
                if t.sources.get(key) == "upper bound":
                    item.setForeground(Qt.darkYellow)
                row.append(item)
            items.append(row)
        self._fill([t.name for t in self._base], [c[0] for c in TERM_COLUMNS], items)
        for col in range(self.table.columnCount()):
            self.table.horizontalHeaderItem(col).setToolTip(TERMS_UNITS_TIP)

    def _mark_edit(self, item: QTableWidgetItem) -> None:
        font = item.font()
        font.setBold(True)
        item.setFont(font)

    def _reset(self) -> None:
        self._show_base()
        self.edited.emit()


class CorrelationBox(_TableBox):
    """The n x n correlation rho, kept symmetric as the user edits it; ``recompute`` asks for the data's."""

    recompute = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(
            "Correlation ρ between gyros",
            RHO_COMPUTED,
            "Recompute",
            "Compute the correlation from the data again (your edits are discarded)",
            parent,
        )
        self.table.setToolTip("Correlation coefficient between each pair of gyros; edit a cell to change it")
        self._computed: np.ndarray | None = None
        self.button.clicked.connect(self.recompute)

    def set_correlation(self, rho: np.ndarray, names: Sequence[str]) -> None:
        """Show the computed correlation (this discards edits)."""
        self._computed = np.array(rho, dtype=float)
        self.source.setText(RHO_COMPUTED)
        n = self._computed.shape[0]
        items = [[_number_item(self._computed[i, j], editable=i != j) for j in range(n)] for i in range(n)]
        self._fill(names, names, items)

    def edited_correlation(self) -> np.ndarray | None:
        """The matrix as shown, or ``None`` when it is the computed one (to the digits shown). Raises
        ValueError on a cell that is not a number."""
        if self._computed is None:
            return None
        n = self._computed.shape[0]
        cells = [[float(self.table.item(i, j).text().replace(",", ".")) for j in range(n)] for i in range(n)]
        shown_computed = np.array([[float(shown(v)) for v in row] for row in self._computed])
        return None if np.array_equal(np.array(cells), shown_computed) else np.array(cells)

    def apply(self, rho: Sequence[Sequence[float]]) -> None:
        """Type an edited correlation into the table (ignored unless it has the table's shape)."""
        rho = np.asarray(rho, dtype=float)
        if self._computed is None or rho.shape != self._computed.shape:
            return
        for i, j in zip(*np.triu_indices(rho.shape[0], k=1)):
            self.table.item(i, j).setText(f"{rho[i, j]:.12g}")

    def _mark_edit(self, item: QTableWidgetItem) -> None:
        mirror = self.table.item(item.column(), item.row())
        if mirror is not None:
            mirror.setText(item.text())
        self.source.setText(RHO_EDITED)
