"""The comparison's coefficient table: the recordings' coefficients side by side, with σ and flags.

One row per recording and gyro, the columns of the characterisation report's coefficient table
(recording, gyro, Q N B K R in the display unit, Tc, flags): each row is
:func:`vgyro_gui.io.report_html.coefficient_row`, so the table and the report exported from it say
the same numbers with the same digits (``core.number_text``) and the same flags. The recording's
cell carries its colour in the overlay (:func:`vgyro_gui.core.palette.gyro_colour` of its place in
the set) and, as its tooltip, the file and every note of its own analysis; a doubtful row reads ⚠
in its flags and its flags in red.
"""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import Qt
from PySide6.QtGui import QBrush, QColor, QFont
from PySide6.QtWidgets import QAbstractItemView, QHeaderView, QTableWidget, QTableWidgetItem

from vgyro_gui.core.characterisation import Characterised
from vgyro_gui.core.palette import gyro_colour
from vgyro_gui.gui.widgets.coefficient_table import WARNING_MARK
from vgyro_gui.gui.widgets.table_copy import install_copy
from vgyro_gui.io.report_html import ShownTerms, coefficient_header, coefficient_row, recording_labels

#: the colour of a doubtful row's flags (the report's ``.flag``)
FLAG_COLOUR = "#aa3333"
#: the role under which each row's first cell keeps the recording's source
SOURCE_ROLE = Qt.UserRole + 1


class ComparisonTable(QTableWidget):
    """The recordings' coefficients (see the module docstring); :meth:`show_items` fills it."""

    def __init__(self, parent=None) -> None:
        super().__init__(0, 0, parent)
        self.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.setAlternatingRowColors(True)
        self.verticalHeader().hide()
        self.verticalHeader().setDefaultSectionSize(self.fontMetrics().height() + 6)  # compact rows
        self.setWordWrap(False)
        install_copy(self)
        self.show_items([], [], "deg/h")

    def show_items(
        self, items: Sequence[Characterised], views: Sequence[ShownTerms | None], units: str
    ) -> None:
        """One row per gyro of each item (recording ``k`` in colour ``k``), ``views`` the terms shown
        in place of each item's joint fit (None: the joint fit's), in the display unit ``units``."""
        head = ["recording", "gyro", *coefficient_header(units), "flags"]
        self.clearContents()
        self.setColumnCount(len(head))
        self.setHorizontalHeaderLabels(head)
        labels = recording_labels(items) if items else []
        rows = [(k, item, j) for k, item in enumerate(items) for j in range(len(item.analysis.gyros))]
        self.setRowCount(len(rows))
        bold = QFont(self.font())
        bold.setBold(True)
        for row, (k, item, j) in enumerate(rows):
            texts, words, doubtful = coefficient_row(item, j, units, views[k])
            flags = (f"{WARNING_MARK} " if doubtful else "") + ("; ".join(words) or "—")
            cells = [labels[k], item.analysis.gyros[j].name, *texts, flags]
            for col, text in enumerate(cells):
                cell = QTableWidgetItem(text)
                if col >= 2:
                    cell.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
                self.setItem(row, col, cell)
            first = self.item(row, 0)
            first.setForeground(QBrush(QColor(gyro_colour(k))))
            first.setFont(bold)
            first.setData(SOURCE_ROLE, item.source)
            first.setToolTip("\n".join([item.source, *item.analysis.notes]))  # its own notes
            last = self.item(row, len(cells) - 1)
            last.setTextAlignment(Qt.AlignLeft | Qt.AlignVCenter)
            if doubtful:
                last.setForeground(QBrush(QColor(FLAG_COLOUR)))
        header = self.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeToContents)
        header.setStretchLastSection(True)

    def text(self, row: int, column: int) -> str:
        """The text of a cell ("" when empty)."""
        item = self.item(row, column)
        return "" if item is None else item.text()

    def selected_sources(self) -> list[str]:
        """The sources of the recordings whose rows are selected, in table order."""
        rows = sorted({i.row() for i in self.selectedIndexes()})
        return list(dict.fromkeys(self.item(r, 0).data(SOURCE_ROLE) for r in rows))
