"""The Allan tab's "Read as rad/s": the units plausibility note as a choice.

A file that declares no units is read as deg/s; when its white-noise levels are outside every MEMS
gyro's, the loader's note (:mod:`vgyro_gui.core.unit_sense`) suggests the unit that would put them
inside. :class:`UnitOffer` shows one button per unit suggested; a click asks for the file to be read
again in it (the tab's ``reinterpret_requested``, as its "File holds" selector does). The re-read
file then declares the unit, so the note and the buttons go. Hidden for a live recording (no file)
and for a file without the note.
"""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QHBoxLayout, QLabel, QPushButton, QWidget

from vgyro_gui.core.unit_sense import suggested_units


class UnitOffer(QWidget):
    """A row "The file declares no units, and read as deg/s its levels fit no MEMS gyro: [Read as
    rad/s]", shown when the levels suggest a unit.

    Signals
    -------
    chosen(str) : the unit the user chose to read the file's rates in (e.g. ``rad/s``).
    """

    chosen = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._row = QHBoxLayout(self)
        self._row.setContentsMargins(0, 0, 0, 0)
        self._row.addWidget(
            QLabel("The file declares no units, and read as deg/s its levels fit no MEMS gyro:")
        )
        self._row.addStretch(1)
        self.buttons: list[QPushButton] = []
        self.hide()

    def show_for(self, recording) -> None:
        """One button per unit ``recording``'s warnings suggest (none, and hidden, for a live one)."""
        for button in self.buttons:
            self._row.removeWidget(button)
            button.deleteLater()
        units = () if recording is None or recording.path is None else suggested_units(recording.warnings)
        self.buttons = []
        for unit in units:
            button = QPushButton(f"Read as {unit}")
            button.setToolTip(f"Read the file again with its rates in {unit} (as --units {unit})")
            button.clicked.connect(lambda _checked=False, u=unit: self.chosen.emit(u))
            self._row.insertWidget(self._row.count() - 1, button)  # before the stretch
            self.buttons.append(button)
        self.setVisible(bool(units))
