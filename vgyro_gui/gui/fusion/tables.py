"""The Fusion tab's two editable tables: each gyro's noise terms and the correlation rho between gyros.

Each is a group box with a line saying where the values came from, the table, and one button (Reset
the terms, Recompute rho). The numbers live in the workspace's
:class:`~vgyro_gui.workspace.fusion_state.FusionState`: the boxes show them (to :func:`shown` digits)
and write a cell the user edits into it as a number (a cell that does not read is refused with
``invalid`` and shows the state's value again); nothing reads the cells' text back.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from PySide6.QtCore import Qt, QTimer, Signal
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

from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.errors import DataError
from vgyro_gui.workspace.fusion_state import BOUND, LEFT_OUT, TERM_FIELDS, FusionState, parse_term

#: headers of the terms table's columns, by GyroTermsUsed field (the state's :data:`TERM_FIELDS`)
TERM_HEADERS = {"N_deg_rh": "N  deg/√h", "K_deg_h15": "K  deg/h^1.5", "Q_deg": "Q  deg"}
#: the terms table's header tooltip: an input, in the customary units whatever the display unit
TERMS_UNITS_TIP = (
    "The filters' input, in the customary IEEE Std 952 units (N deg/√h, K deg/h^1.5, Q deg)\n"
    "whatever the tab's Units choice (that one only changes the results shown)"
)
#: what a bound cell's tooltip adds (the "K bounds" choice of the panel decides)
BOUND_TIPS = {
    BOUND: "\nnot identified: the Allan curve gives only this 2σ upper bound, used as the value\n"
    '(K bounds: "Leave the term out" uses 0 instead; type a number to use your own)',
    LEFT_OUT: "\nnot identified, and its 2σ bound left out (K bounds): 0 is used",
}
RHO_COMPUTED = "computed from the detrended drift (as in the paper's Table 2)"
RHO_EDITED = "edited by you (Recompute restores the data's values)"


def shown(value: float | None) -> str:
    """A table cell's text: 5 significant digits, "—" for None."""
    return "—" if value is None else f"{value:.5g}"


def term_text(t: GyroTermsUsed, field: str) -> str:
    """A terms cell's text: the value to 3 significant digits (a fitted term is known to about ±10 % at
    best); a 2-sigma bound as a bound, "≤ 691 (2σ bound)", never as a value; a bound left out as
    "0 (≤ 691 left out)"."""
    source = t.sources.get(TERM_FIELDS[field], "")
    value = getattr(t, field)
    if source == BOUND:
        return f"≤ {value:.3g} (2σ bound)"
    if source == LEFT_OUT:
        given = "K" if field == "K_deg_h15" else TERM_FIELDS[field]
        return f"0 ({given} bound left out)"
    return "—" if value is None else f"{value:.3g}"


def _number_item(value: float | None, editable: bool = True, text: str | None = None) -> QTableWidgetItem:
    item = QTableWidgetItem(shown(value) if text is None else text)
    item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
    if not editable:
        item.setFlags(item.flags() & ~Qt.ItemIsEditable)
    return item


def _put(table: QTableWidget, row: int, column: int, item: QTableWidgetItem) -> None:
    """Show ``item`` at (row, column): into the item there when there is one (the cell may be the one
    whose edit is being handled: it must not be deleted under its own signal)."""
    old = table.item(row, column)
    if old is None:
        table.setItem(row, column, item)
        return
    old.setText(item.text())
    old.setFlags(item.flags())
    old.setFont(item.font())
    old.setForeground(item.foreground())
    old.setToolTip(item.toolTip())
    old.setTextAlignment(Qt.Alignment(item.textAlignment()))


class _TableBox(QGroupBox):
    """A titled box: the source line, a table as tall as its rows, a button at the right.

    ``invalid(str)`` says why a cell the user typed was refused.
    """

    invalid = Signal(str)

    def __init__(
        self, title: str, source: str, button: str, button_tip: str, parent: QWidget | None = None
    ) -> None:
        super().__init__(title, parent)
        self.source = QLabel(source)
        self.source.setWordWrap(True)
        self.table = QTableWidget(0, 0)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.table.verticalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        # a row that grows once laid out (a "≤ 193 (2σ bound)" cell wrapping) grows the table with it
        self.table.verticalHeader().sectionResized.connect(lambda *_: self._fit_height())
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
                _put(table, r, c, item)
        self._fit_height()
        self._filling = False

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        """Rows filled while hidden (behind another tab) wrap at the width they have now."""
        super().showEvent(event)
        QTimer.singleShot(0, self, self._refit)

    def _refit(self) -> None:
        self.table.resizeRowsToContents()
        self._fit_height()

    def _fit_height(self) -> None:
        """The table exactly as tall as its header and rows (it never scrolls); a header not yet
        shown (the tab filled behind another) counts at its size hint."""
        table = self.table
        header = table.horizontalHeader()
        height = max(header.height(), header.sizeHint().height()) + 2 * table.frameWidth()
        table.setFixedHeight(height + sum(table.rowHeight(r) for r in range(table.rowCount())))

    def _on_item_changed(self, item: QTableWidgetItem) -> None:
        if self._filling:
            return
        try:
            self._write(item.row(), item.column(), item.text())
        except DataError as exc:
            self.invalid.emit(str(exc))
            self._show_state()

    def _write(self, row: int, column: int, text: str) -> None:
        """Write the user's ``text`` of a cell into the state (DataError when it does not read)."""
        raise NotImplementedError

    def _show_state(self) -> None:
        """Show the state's numbers again."""
        raise NotImplementedError


class TermsBox(_TableBox):
    """Each gyro's N, K, Q as the run will use them (``state.terms``); Reset puts back the values given."""

    def __init__(self, state: FusionState, parent: QWidget | None = None) -> None:
        super().__init__(
            "Noise terms per gyro",
            state.source,
            "Reset",
            "Put back the terms given (from the Allan tab, or estimated): your edits are discarded",
            parent,
        )
        self.state = state
        self.table.setToolTip(
            "N angle random walk, K rate random walk, Q quantization of each gyro, as the filters use\n"
            "them; double-click a cell to edit it (edited cells are bold)"
        )
        self._show_state()
        self.button.clicked.connect(state.reset_terms)
        state.terms_changed.connect(lambda _terms: self._show_state())

    def _write(self, row: int, column: int, text: str) -> None:
        field = list(TERM_FIELDS)[column]
        terms = self.state.terms[row]
        if text.strip() == term_text(terms, field):
            return  # the value shown, to its digits (or the bound as shown): the full-precision one stays
        self.state.edit_term(row, field, parse_term(text, terms.name, TERM_FIELDS[field]))

    def _show_state(self) -> None:
        self.source.setText(self.state.source)
        terms: tuple[GyroTermsUsed, ...] = self.state.terms
        items = []
        for t in terms:
            row = []
            for field, key in TERM_FIELDS.items():
                item = _number_item(getattr(t, field), text=term_text(t, field))
                source = t.sources.get(key, "")
                item.setToolTip(f"{t.name} {key}: {source}" + BOUND_TIPS.get(source, ""))
                if source in BOUND_TIPS:
                    item.setForeground(Qt.darkYellow)
                if source == "edited":
                    font = item.font()
                    font.setBold(True)
                    item.setFont(font)
                row.append(item)
            items.append(row)
        self._fill([t.name for t in terms], list(TERM_HEADERS.values()), items)
        for col in range(self.table.columnCount()):
            self.table.horizontalHeaderItem(col).setToolTip(TERMS_UNITS_TIP)


class CorrelationBox(_TableBox):
    """The n x n correlation rho: the computed one, or the state's edited one, kept symmetric;
    ``recompute`` asks for the data's."""

    recompute = Signal()

    def __init__(self, state: FusionState, parent: QWidget | None = None) -> None:
        super().__init__(
            "Correlation ρ between gyros",
            RHO_COMPUTED,
            "Recompute",
            "Compute the correlation from the data again (your edits are discarded)",
            parent,
        )
        self.state = state
        self.table.setToolTip("Correlation coefficient between each pair of gyros; edit a cell to change it")
        self._computed: np.ndarray | None = None
        self._names: tuple[str, ...] = ()
        self.button.clicked.connect(self._recompute)
        state.correlation_changed.connect(lambda _rho: self._show_state())

    def set_correlation(self, rho: np.ndarray | None, names: Sequence[str]) -> None:
        """The computed correlation of the gyros ``names`` (None: not computed yet)."""
        self._computed = None if rho is None else np.array(rho, dtype=float)
        self._names = tuple(names)
        self._show_state()

    def shown_matrix(self) -> np.ndarray | None:
        """The matrix shown: the edited one, else the computed one."""
        edited = self.state.correlation
        if edited is not None and self._computed is not None and edited.shape == self._computed.shape:
            return edited
        return self._computed

    def edited(self) -> np.ndarray | None:
        """The user's correlation when it is the one shown, else None (the computed one stands)."""
        rho = self.shown_matrix()
        return rho if rho is not None and rho is self.state.correlation else None

    def _write(self, row: int, column: int, text: str) -> None:
        rho = self.shown_matrix()
        if rho is None or text.strip() == shown(rho[row, column]):
            return
        try:
            value = float(text.strip().replace(",", "."))
        except ValueError:
            value = np.nan
        if not -1.0 <= value <= 1.0:
            pair = f"{self._names[row]}-{self._names[column]}"
            raise DataError(f"ρ {pair}: {text.strip()!r} must be a number from -1 to 1")
        rho = rho.copy()
        rho[row, column] = rho[column, row] = value
        self.state.set_correlation(rho)

    def _recompute(self) -> None:
        self.state.set_correlation(None)
        self.recompute.emit()

    def _show_state(self) -> None:
        rho = self.shown_matrix()
        self.source.setText(RHO_COMPUTED if self.edited() is None else RHO_EDITED)
        if rho is None:
            self._fill([], [], [])
            return
        n = rho.shape[0]
        items = [[_number_item(rho[i, j], editable=i != j) for j in range(n)] for i in range(n)]
        self._fill(self._names, self._names, items)
