"""A compact picker of channels (gyros): a button showing "Channels 6/24" that opens a checkable list.

Used by the Acquisition tab (which gyros to plot) and the Fusion tab (which gyros to fuse). The list
stays open while the user ticks items; "All", "None" and a name filter help with 24 or more.

An array board's channels are grouped (:meth:`ChannelPicker.set_groups`, :func:`board_groups`): a
heading per IMU ("IMU 2  (map -y,-x,-z)"), its gyros under it, each with the board axis it gives
("gyro2_y → board −x"); headings are not channels (the indices, ``names`` and ``selected`` are the
channels' only, as without groups).
"""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import QSize, Qt, Signal
from PySide6.QtGui import QColor, QFont, QIcon, QPixmap
from PySide6.QtWidgets import (
    QHBoxLayout,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QMenu,
    QPushButton,
    QStyle,
    QToolButton,
    QVBoxLayout,
    QWidget,
    QWidgetAction,
)

from vgyro_gui.core.array.axis_map import AXES
from vgyro_gui.core.array.board import Board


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
        self._items: list[QListWidgetItem] = []  # the channels' items, in channel order
        self._names: list[str] = []
        self._colours = None
        self.set_names([])

    def set_names(self, names: Sequence[str], selected: Sequence[int] | None = None, colours=None) -> None:
        """Offer ``names`` with ``selected`` ticked (all when None); ``colours``: one swatch each. Any
        grouping is dropped (:meth:`set_groups` groups them again)."""
        self._names, self._colours = list(names), colours
        self._fill([(None, list(range(len(names))))], {}, selected)

    def set_groups(
        self, groups: Sequence[tuple[str, Sequence[int]]], notes: dict[int, str] | None = None
    ) -> None:
        """Show the channels offered under headings: ``(heading, channel indices)`` each (channels in
        no group follow, under "other"); ``notes``: a text after a channel's name (its board axis).
        The ticks stay."""
        placed = {i for _, indices in groups for i in indices}
        rest = [i for i in range(len(self._names)) if i not in placed]
        chosen = self.selected()
        self._fill([*groups, *([("other", rest)] if rest else [])], notes or {}, chosen)

    def _fill(self, groups, notes: dict[int, str], selected: Sequence[int] | None) -> None:
        self._updating = True
        self.list.clear()
        names = self._names
        chosen = set(range(len(names))) if selected is None else set(selected)
        items: dict[int, QListWidgetItem] = {}
        for heading, indices in groups:
            if heading is not None:
                head = QListWidgetItem(heading)
                head.setFlags(Qt.ItemIsEnabled)
                font = QFont(head.font())
                font.setBold(True)
                head.setFont(font)
                self.list.addItem(head)
            for i in indices:
                item = QListWidgetItem(names[i] + (f"  {notes[i]}" if i in notes else ""))
                item.setData(Qt.UserRole, i)
                item.setFlags(item.flags() | Qt.ItemIsUserCheckable)
                item.setCheckState(Qt.Checked if i in chosen else Qt.Unchecked)
                if self._colours is not None:
                    swatch = QPixmap(10, 10)
                    swatch.fill(QColor(self._colours(i)))
                    item.setIcon(QIcon(swatch))
                self.list.addItem(item)
                items[i] = item
        self._items = [items[i] for i in range(len(names))]
        rows = max(1, self.list.count())
        self.list.setFixedHeight(min(360, 6 + rows * self.list.sizeHintForRow(0)))
        self._updating = False
        self._update_text()

    @property
    def grouped(self) -> bool:
        """Whether the channels are shown under headings (:meth:`set_groups`)."""
        return self.list.count() != len(self._items)

    @property
    def names(self) -> list[str]:
        """The channels offered."""
        return list(self._names)

    def indices_of(self, names: Sequence[str]) -> list[int] | None:
        """The positions of ``names`` among the channels offered (None when one is not offered)."""
        offered = {name: i for i, name in enumerate(self.names)}
        if not all(name in offered for name in names):
            return None
        return [offered[name] for name in names]

    def selected(self) -> list[int]:
        """Indices of the ticked channels, in order."""
        return [i for i, item in enumerate(self._items) if item.checkState() == Qt.Checked]

    def set_selected(self, indices: Sequence[int]) -> None:
        """Tick exactly ``indices`` (emits ``selection_changed``)."""
        wanted = set(indices)
        self._updating = True
        for i, item in enumerate(self._items):
            item.setCheckState(Qt.Checked if i in wanted else Qt.Unchecked)
        self._updating = False
        self._changed()

    def _set_visible_checked(self, checked: bool) -> None:
        keep = {i for i in self.selected() if self._items[i].isHidden()}
        shown = {i for i, item in enumerate(self._items) if not item.isHidden()}
        self.set_selected(sorted(keep | shown) if checked else sorted(keep))

    def _filter(self, text: str) -> None:
        for item in self._items:
            item.setHidden(bool(text) and text.lower() not in item.text().lower())

    def _item_changed(self, item: QListWidgetItem) -> None:
        if not self._updating:
            self._changed()

    def _changed(self) -> None:
        if len(self.selected()) < min(self.minimum, len(self._items)):
            self._updating = True  # undo: keep the first `minimum` channels
            for item in self._items[: self.minimum]:
                item.setCheckState(Qt.Checked)
            self._updating = False
        self._update_text()
        self.selection_changed.emit(self.selected())

    def _update_text(self) -> None:
        self.setText(f"{self._label} {len(self.selected())}/{len(self._items)}")

    def sizeHint(self) -> QSize:  # noqa: N802 - Qt API
        """Qt's hint with room for the menu arrow: an InstantPopup button's leaves none, and the arrow
        covered the count's last character ("Channels 3/3" read "3/3.")."""
        hint = super().sizeHint()
        return QSize(
            hint.width() + self.style().pixelMetric(QStyle.PM_MenuButtonIndicator, None, self), hint.height()
        )

    def minimumSizeHint(self) -> QSize:  # noqa: N802 - Qt API
        return self.sizeHint()


def board_groups(board: Board, names: Sequence[str]) -> tuple[list[tuple[str, list[int]]], dict[int, str]]:
    """The channel picker's groups for ``board`` over the channels ``names``: a heading per IMU with
    its map into the board frame, its gyros (those of ``names``), and each gyro's note, the board axis
    it gives ("→ board -x"; "→ mixed" for a map that is not a signed permutation)."""
    index = {name: i for i, name in enumerate(names)}
    groups, notes = [], {}
    for k, (imu, text) in enumerate(zip(board.imus, board.map_texts())):
        rotation = board.rotation(k)
        members = []
        for axis, channel in enumerate(imu.gyros):
            if channel not in index:
                continue
            members.append(index[channel])
            column = rotation[:, axis]  # where this gyro's axis points in the board frame
            big = [b for b in range(3) if abs(column[b]) > 1e-9]
            sign = "−" if len(big) == 1 and column[big[0]] < 0 else ""
            notes[index[channel]] = f"→ board {sign}{AXES[big[0]]}" if len(big) == 1 else "→ mixed"
        groups.append((f"IMU {imu.name}  (map {text})", members))
    return groups, notes
