"""The fit panel's checks on the joint model: its tau range set by hand, "simulate from these terms",
"apply this range to all gyros", and the warning line that says when a model is rejected."""

from __future__ import annotations

import math

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QHBoxLayout, QLabel, QLineEdit, QPushButton, QVBoxLayout, QWidget

from vgyro_gui.errors import DataError

WARNING_STYLE = "QLabel { color: #9a4a00; background: #fff4e0; border: 1px solid #e0b070; padding: 3px; }"


def parse_range(text: str) -> tuple[float, float] | None:
    """``"MIN:MAX"`` [s] (or ``"MIN MAX"``, ``"MIN-MAX"``) -> ``(MIN, MAX)``; empty or "auto" -> None.

    Raises
    ------
    DataError
        When the text is not two positive increasing numbers.
    """
    text = text.strip().lower()
    if text in ("", "auto"):
        return None
    for sep in (":", " ", ".."):
        if sep in text:
            lo, _, hi = text.partition(sep)
            break
    else:
        raise DataError(f"τ range '{text}': give MIN:MAX in seconds, e.g. 0.1:1000, or leave it empty")
    try:
        values = float(lo), float(hi)
    except ValueError:
        values = None
    if values is None or not all(math.isfinite(v) and v > 0 for v in values) or values[0] >= values[1]:
        raise DataError(f"τ range '{text}': give MIN:MAX in seconds with 0 < MIN < MAX")
    return values


class JointControls(QWidget):
    """Widgets only; the panel does the work.

    Signals
    -------
    range_edited(object) : the joint fit's tau range, ``(min, max)`` [s] or None (automatic).
    simulate_requested() : "Simulate from these terms" was clicked.
    apply_all_requested() : "Apply these ranges to all gyros" was clicked.
    """

    range_edited = Signal(object)
    simulate_requested = Signal()
    apply_all_requested = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.range_edit = QLineEdit()
        self.range_edit.setPlaceholderText("auto (e.g. 0.1:1000)")
        self.range_edit.setToolTip(
            "The τ range [s] the joint fit uses, MIN:MAX. Empty: automatic (the short taus bent by the "
            "sensor's bandwidth are left out, and the notes say so)"
        )
        self.range_edit.editingFinished.connect(self._range_done)
        self.simulate_button = QPushButton("Simulate from these terms")
        self.simulate_button.setToolTip(
            "Simulate a recording as long as this one from the coefficients shown and overlay its Allan "
            "deviation: where it leaves the measured curve, the model is wrong"
        )
        self.simulate_button.clicked.connect(self.simulate_requested.emit)
        self.apply_all_button = QPushButton("Apply these ranges to all gyros")
        self.apply_all_button.setToolTip("Give every gyro the shown gyro's slope-fit ranges and ticked terms")
        self.apply_all_button.clicked.connect(self.apply_all_requested.emit)
        self.warning = QLabel()
        self.warning.setWordWrap(True)
        self.warning.setStyleSheet(WARNING_STYLE)
        self.warning.hide()
        self.error = ""
        row = QHBoxLayout()
        row.addWidget(QLabel("Joint-fit τ range [s]"))
        row.addWidget(self.range_edit, 1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(row)
        layout.addWidget(self.simulate_button)
        layout.addWidget(self.apply_all_button)
        layout.addWidget(self.warning)

    def show_mode(self, mode: str) -> None:
        """The range and the simulation belong to the joint fit, "apply to all" to the slope fits."""
        joint = mode == "joint"
        for w in (self.range_edit, self.simulate_button):
            w.setEnabled(joint)
        self.apply_all_button.setEnabled(not joint)

    def set_warnings(self, lines: list[str]) -> None:
        """Show the poor-fit notes (hidden when there are none)."""
        self.warning.setText("\n".join(f"⚠ {line}" for line in lines))
        self.warning.setVisible(bool(lines))

    def _range_done(self) -> None:
        try:
            value = parse_range(self.range_edit.text())
        except DataError as exc:
            self.error = str(exc)
            self.range_edit.setStyleSheet("QLineEdit { background: #ffe0e0; }")
            self.range_edit.setToolTip(self.error)
            return
        self.error = ""
        self.range_edit.setStyleSheet("")
        self.range_edited.emit(value)
