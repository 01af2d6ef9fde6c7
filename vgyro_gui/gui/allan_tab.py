"""The Allan tab (placeholder until its issue lands; replace this whole module)."""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget


class AllanTab(QWidget):
    """Placeholder Allan tab with the interface the main window uses."""

    error = Signal(str)
    analyse_requested = Signal(object)
    noise_terms_changed = Signal(object)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        layout = QVBoxLayout(self)
        self.label = QLabel("Allan: not available yet")
        layout.addWidget(self.label)

    def set_recording(self, recording) -> None:
        self.label.setText(f"Allan: {recording.samples} samples")

    def set_noise_terms(self, terms) -> None:
        pass

    def connect_simulated(self) -> None:
        pass

    def connect_port(self, path: str) -> None:
        pass

    def export(self) -> None:
        pass

    def shutdown(self) -> None:
        pass
