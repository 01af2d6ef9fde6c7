"""The "Bandwidth (Hz)" field beside the omega step of the Fusion tab: either one sets the other.

- Empty (default): the omega step rules (its own field, or its default); after a run the field shows
  VG1's bandwidth as its placeholder.
- A bandwidth typed in: each virtual gyroscope's omega step is tuned to it by the core
  (``FusionOptions.bandwidth_hz``); the omega step field is disabled and shows VG1's tuned step after a
  run.
- Editing the omega step (or ticking its "default") clears the bandwidth.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtGui import QDoubleValidator
from PySide6.QtWidgets import QCheckBox, QLineEdit

from vgyro_gui.core.fusion.pipeline import FusionResult


class BandwidthField(QLineEdit):
    """The bandwidth entry, linked to the omega step's ``default`` box and field.

    Parameters
    ----------
    omega_default, omega_edit : QCheckBox, QLineEdit
        The omega step's widgets.
    changed : callable
        Called when the user changes the bandwidth (the panel's "settings changed").
    """

    def __init__(self, omega_default: QCheckBox, omega_edit: QLineEdit, changed: Callable[[], None]) -> None:
        super().__init__()
        self._omega_default, self._omega_edit = omega_default, omega_edit
        self.setValidator(QDoubleValidator(1e-9, 1e6, 6, self))
        self.setPlaceholderText("VG1's, after a run")
        self.setToolTip(
            "-3 dB bandwidth, Hz, of the gain from a rate common to all gyros to each virtual gyroscope.\n"
            "Set it and each VG's omega step is found for it (and the comparison methods use it);\n"
            "leave it empty to set the omega step instead."
        )
        self._changed = changed
        self.editingFinished.connect(lambda: (self.sync(), changed()))
        omega_edit.textEdited.connect(lambda _text: self.clear_bandwidth())
        omega_default.clicked.connect(lambda _on: self.clear_bandwidth())

    def value(self) -> float | None:
        """The bandwidth asked for, Hz, or ``None`` (raises ValueError on an unreadable number)."""
        text = self.text().strip().replace(",", ".")
        return float(text) if text else None

    def clear_bandwidth(self) -> None:
        """The user set the omega step: the bandwidth no longer applies."""
        if self.text():
            self.clear()
            self.sync()
            self._changed()

    def set_value(self, hz: float | None) -> None:
        """Set the field (e.g. from a session), ``None`` to clear it."""
        self.setText("" if hz is None else f"{hz:.6g}")
        self.sync()

    def show_result(self, r: FusionResult) -> None:
        """After a run: VG1's bandwidth as the placeholder, or the tuned omega step in its field."""
        self.setPlaceholderText(f"{r.vg1_bandwidth_hz:.4g}")
        if self.text():
            self._omega_edit.setText(f"{r.omega_std:.4g}")

    def sync(self) -> None:
        """Enable the omega step widgets as the bandwidth allows."""
        tuned = bool(self.text())
        if tuned:
            self._omega_default.setChecked(False)
        self._omega_edit.setEnabled(not tuned and not self._omega_default.isChecked())
        self._omega_default.setEnabled(not tuned)
