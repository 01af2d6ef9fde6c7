"""Copy a table to the clipboard: a "Copy" context menu and Ctrl+C on every results table.

The text is tab-separated with a header line (the column titles; the row titles come first when the
table shows them), so that it pastes into a spreadsheet as cells. With cells selected, the rows and
columns they span are copied; with none, the whole table.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QAction, QGuiApplication, QKeyEvent, QKeySequence
from PySide6.QtWidgets import QTableWidget


def _clean(text: str) -> str:
    """One cell as one spreadsheet cell: no tabs or line breaks inside."""
    return " ".join(text.split())


def table_text(table: QTableWidget, selection_only: bool = True) -> str:
    """The table (or the rows and columns its selected cells span) as tab-separated text with headers."""
    selected = table.selectedIndexes() if selection_only else []
    rows = sorted({i.row() for i in selected}) or list(range(table.rowCount()))
    columns = sorted({i.column() for i in selected}) or list(range(table.columnCount()))
    columns = [c for c in columns if not table.isColumnHidden(c)]
    with_row_titles = table.verticalHeader().isVisible()

    def header(item, fallback: str) -> str:
        return _clean(item.text()) if item is not None else fallback

    lines = []
    titles = [header(table.horizontalHeaderItem(c), str(c + 1)) for c in columns]
    lines.append("\t".join(([""] if with_row_titles else []) + titles))
    for r in rows:
        if table.isRowHidden(r):
            continue
        cells = [_clean(table.item(r, c).text()) if table.item(r, c) is not None else "" for c in columns]
        if with_row_titles:
            cells.insert(0, header(table.verticalHeaderItem(r), str(r + 1)))
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


def copy_table(table: QTableWidget, selection_only: bool = True) -> str:
    """Put :func:`table_text` on the clipboard; returns the text."""
    text = table_text(table, selection_only)
    QGuiApplication.clipboard().setText(text)
    return text


class _CopyKey(QObject):
    """Ctrl+C on the table itself copies it (a table view's own Ctrl+C copies one cell's text only; a
    cell's editor keeps its own Ctrl+C, since the keys then go to the editor)."""

    def __init__(self, table: QTableWidget) -> None:
        super().__init__(table)
        self._table = table

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 - Qt API
        if event.type() in (QEvent.ShortcutOverride, QEvent.KeyPress) and isinstance(event, QKeyEvent):
            if event.matches(QKeySequence.Copy):
                if event.type() == QEvent.KeyPress:
                    copy_table(self._table)
                event.accept()
                return True
        return False


def install_copy(table: QTableWidget) -> None:
    """Give ``table`` a context menu with "Copy" (Ctrl+C: the selection, else everything) and
    "Copy whole table"."""
    copy = QAction("Copy", table)
    copy.setShortcut(QKeySequence.Copy)
    copy.setShortcutContext(Qt.WidgetShortcut)  # shown in the menu; the key itself is :class:`_CopyKey`'s
    copy.triggered.connect(lambda: copy_table(table))
    table.installEventFilter(_CopyKey(table))
    whole = QAction("Copy whole table", table)
    whole.triggered.connect(lambda: copy_table(table, selection_only=False))
    table.addAction(copy)
    table.addAction(whole)
    table.setContextMenuPolicy(Qt.ActionsContextMenu)
    tip = table.toolTip()
    note = "Ctrl+C or right-click: copy (tab-separated, with headers)"
    table.setToolTip(f"{tip}\n{note}" if tip else note)
