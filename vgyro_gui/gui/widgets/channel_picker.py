"""A compact picker of channels (gyros): a button showing "Channels 6/24" that opens a checkable list.

Used by the Acquisition tab (which gyros to plot) and the Fusion tab (which gyros to fuse). The list
stays open while the user ticks items; "All", "None" and a name filter help with 24 or more.
"""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor, QIcon, QPixmap
from PySide6.QtWidgets import (
    QHBoxLayout,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QMenu,
    QPushButton,
    QToolButton,
    QVBoxLayout,
    QWidget,
    QWidgetAction,
)


class ChannelPicker(QToolButton):
    """Choose a subset of ``names``.

    Parameters
    ----------
    label : str
        The button's text before the count ("Channels", "Fuse").
    minimum : int
        Fewest channels the user may leave ticked (Fusion needs 2); unticking below it is undone.

    Signals
    -------
    selection_changed(list)
        The chosen indices, in order, after each change by the user.
    """

    selection_changed = Signal(list)

    def __init__(self, label: str = "Channels", minimum: int = 0, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._label = label
        self.minimum = int(minimum)
        self.setPopupMode(QToolButton.InstantPopup)
        self.setToolTip("Choose the channels")
        self.list = QListWidget()
        self.list.setMinimumWidth(220)
        self.list.itemChanged.connect(self._item_changed)
        self.filter = QLineEdit()
        self.filter.setPlaceholderText("filter: e.g. gyro1 or _z")
        self.filter.setToolTip("Show only the channels whose name contains this text")
        self.filter.textChanged.connect(self._filter)
        all_button, none_button = QPushButton("All"), QPushButton("None")
        all_button.setToolTip("Tick every channel shown")
        none_button.setToolTip("Untick every channel shown")
        all_button.clicked.connect(lambda: self._set_visible_checked(True))
        none_button.clicked.connect(lambda: self._set_visible_checked(False))
        panel = QWidget()
        layout = QVBoxLayout(panel)
        layout.setContentsMargins(6, 6, 6, 6)
        layout.addWidget(self.filter)
        layout.addWidget(self.list)
        row = QHBoxLayout()
        row.addWidget(all_button)
        row.addWidget(none_button)
        layout.addLayout(row)
        action = QWidgetAction(self)
        action.setDefaultWidget(panel)
        menu = QMenu(self)
        menu.addAction(action)
        self.setMenu(menu)
        self._updating = False
        self.set_names([])

    def set_names(self, names: Sequence[str], selected: Sequence[int] | None = None, colours=None) -> None:
        """Offer ``names`` with ``selected`` ticked (all when None); ``colours``: one swatch each."""
        self._updating = True
        self.list.clear()
        chosen = set(range(len(names))) if selected is None else set(selected)
        for i, name in enumerate(names):
            item = QListWidgetItem(name)
            item.setFlags(item.flags() | Qt.ItemIsUserCheckable)
            item.setCheckState(Qt.Checked if i in chosen else Qt.Unchecked)
            if colours is not None:
                swatch = QPixmap(10, 10)
                swatch.fill(QColor(colours(i)))
                item.setIcon(QIcon(swatch))
            self.list.addItem(item)
        self.list.setFixedHeight(min(360, 6 + max(1, len(names)) * self.list.sizeHintForRow(0)))
        self._updating = False
        self._update_text()

    @property
    def names(self) -> list[str]:
        """The channels offered."""
        return [self.list.item(i).text() for i in range(self.list.count())]

    def indices_of(self, names: Sequence[str]) -> list[int] | None:
        """The positions of ``names`` among the channels offered (None when one is not offered)."""
        offered = {name: i for i, name in enumerate(self.names)}
        if not all(name in offered for name in names):
            return None
        return [offered[name] for name in names]

    def selected(self) -> list[int]:
        """Indices of the ticked channels, in order."""
        return [i for i in range(self.list.count()) if self.list.item(i).checkState() == Qt.Checked]

    def set_selected(self, indices: Sequence[int]) -> None:
        """Tick exactly ``indices`` (emits ``selection_changed``)."""
        wanted = set(indices)
        self._updating = True
        for i in range(self.list.count()):
            self.list.item(i).setCheckState(Qt.Checked if i in wanted else Qt.Unchecked)
        self._updating = False
        self._changed()

    def _set_visible_checked(self, checked: bool) -> None:
        keep = {i for i in self.selected() if self.list.item(i).isHidden()}
        shown = {i for i in range(self.list.count()) if not self.list.item(i).isHidden()}
        self.set_selected(sorted(keep | shown) if checked else sorted(keep))

    def _filter(self, text: str) -> None:
        for i in range(self.list.count()):
            item = self.list.item(i)
            item.setHidden(bool(text) and text.lower() not in item.text().lower())

    def _item_changed(self, item: QListWidgetItem) -> None:
        if not self._updating:
            self._changed()

    def _changed(self) -> None:
        if len(self.selected()) < min(self.minimum, self.list.count()):
            self._updating = True  # undo: keep the first `minimum` channels
            for i in range(min(self.minimum, self.list.count())):
                self.list.item(i).setCheckState(Qt.Checked)
            self._updating = False
        self._update_text()
        self.selection_changed.emit(self.selected())

    def _update_text(self) -> None:
        self.setText(f"{self._label} {len(self.selected())}/{self.list.count()}")
