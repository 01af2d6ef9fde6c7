"""Live numbers: the connection badge, the reader's counters, and per-gyro statistics of the view."""

from __future__ import annotations

import math
from collections.abc import Sequence

from PySide6.QtCore import Qt
from PySide6.QtGui import QFont
from PySide6.QtWidgets import QFrame, QGridLayout, QGroupBox, QLabel, QVBoxLayout, QWidget

from vgyro_gui.acquisition.serial_source import SourceStats
from vgyro_gui.gui.acquisition.live_plots import GYRO_COLOURS

#: state -> (badge text, background, foreground)
BADGES = {
    "disconnected": ("DISCONNECTED", "#6b6b6b", "#ffffff"),
    "connecting": ("CONNECTING...", "#1565c0", "#ffffff"),
    "connected": ("CONNECTED", "#2e7d32", "#ffffff"),
    "reconnecting": ("RECONNECTING...", "#f9a825", "#1a1a1a"),
    "stopped": ("DISCONNECTED", "#6b6b6b", "#ffffff"),
}
COUNTERS = (
    ("frames", "Frames"),
    ("rate_hz", "Frame rate"),
    ("dropped", "Dropped"),
    ("parse_errors", "Parse errors"),
    ("checksum_errors", "Checksum errors"),
    ("reconnects", "Reconnects"),
)
#: counters shown in red once they are not zero
ALARMING = ("dropped", "parse_errors", "checksum_errors", "reconnects")


class StatusPanel(QGroupBox):
    """The connection state at a glance, the counters, and mean / 1-sigma of what the plots show."""

    def __init__(self, n_gyros: int = 3, parent: QWidget | None = None) -> None:
        super().__init__("Status", parent)
        self.badge = QLabel()
        self.badge.setAlignment(Qt.AlignCenter)
        font = QFont(self.badge.font())
        font.setBold(True)
        font.setPointSizeF(font.pointSizeF() * 1.25)
        self.badge.setFont(font)
        self.badge.setMinimumHeight(34)
        self.port_label = QLabel("")
        self.port_label.setWordWrap(True)
        self.port_label.setStyleSheet("color: #555;")

        counters = QGridLayout()
        counters.setVerticalSpacing(2)
        self.counter_labels: dict[str, QLabel] = {}
        for row, (key, text) in enumerate(COUNTERS):
            value = QLabel("-")
            value.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
            value.setTextInteractionFlags(Qt.TextSelectableByMouse)
            counters.addWidget(QLabel(text), row, 0)
            counters.addWidget(value, row, 1)
            self.counter_labels[key] = value

        line = QFrame()
        line.setFrameShape(QFrame.HLine)
        line.setStyleSheet("color: #ccc;")
        gyros = QGridLayout()
        gyros.setVerticalSpacing(2)
        for col, text in enumerate(("In view", "Hz", "mean deg/s", "1σ deg/s")):
            header = QLabel(f"<b>{text}</b>")
            header.setAlignment(Qt.AlignRight if col else Qt.AlignLeft)
            gyros.addWidget(header, 0, col)
        self.gyro_labels: list[list[QLabel]] = []
        for i in range(n_gyros):
            name = QLabel(
                f"<span style='color:{GYRO_COLOURS[i % len(GYRO_COLOURS)]}'>&#9632;</span> gyro{i + 1}"
            )
            gyros.addWidget(name, i + 1, 0)
            cells = []
            for col in (1, 2, 3):
                cell = QLabel("-")
                cell.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
                cell.setTextInteractionFlags(Qt.TextSelectableByMouse)
                gyros.addWidget(cell, i + 1, col)
                cells.append(cell)
            self.gyro_labels.append(cells)
        self.window_label = QLabel("")
        self.window_label.setStyleSheet("color: #555;")

        layout = QVBoxLayout(self)
        layout.addWidget(self.badge)
        layout.addWidget(self.port_label)
        layout.addLayout(counters)
        layout.addWidget(line)
        layout.addLayout(gyros)
        layout.addWidget(self.window_label)
        self.set_state("disconnected")

    @property
    def state(self) -> str:
        """The state shown: disconnected, connecting, connected or reconnecting."""
        return self._state

    def set_state(self, state: str, port: str = "") -> None:
        """Show ``state`` in the badge (``port``: the path, shown under it)."""
        self._state = "disconnected" if state == "stopped" else state
        text, background, foreground = BADGES[state]
        self.badge.setText(text)
        self.badge.setStyleSheet(
            f"background: {background}; color: {foreground}; border-radius: 5px; padding: 4px 10px;"
        )
        self.port_label.setText(port)

    def set_silence(self, port: str, silence_s: float | None) -> None:
        """Under the badge: the port, and how long ago the last frame came when that is over 1 s."""
        if silence_s is None or silence_s < 1.0:
            self.port_label.setText(port)
        else:
            self.port_label.setText(f"{port}<br><b style='color:#c62828'>no frame for {silence_s:.0f} s</b>")

    def set_counters(self, stats: SourceStats | None) -> None:
        """Show the reader's counters (None: dashes); the frame rate only while connected."""
        for key, label in self.counter_labels.items():
            if stats is None:
                label.setText("-")
                label.setStyleSheet("")
                continue
            value = getattr(stats, key)
            if key == "rate_hz" and stats.state != "connected":
                label.setText("-")
                continue
            label.setText(f"{value:.1f} Hz" if key == "rate_hz" else f"{value:,}")
            alarm = key in ALARMING and value > 0
            label.setStyleSheet("color: #c62828; font-weight: bold;" if alarm else "")

    def set_gyro_stats(self, stats: Sequence[tuple[int, float, float, float]], span_s: float) -> None:
        """Per gyro (samples, rate Hz, mean, 1-sigma in deg/s) over the ``span_s`` seconds shown."""
        for cells, (_, rate_hz, mean, sigma) in zip(self.gyro_labels, stats):
            cells[0].setText(_number(rate_hz, "{:.1f}"))
            cells[1].setText(_number(mean, "{:+.4f}"))
            cells[2].setText(_number(sigma, "{:.4f}"))
        samples = stats[0][0] if stats else 0
        self.window_label.setText(f"over the {span_s:,.1f} s shown ({samples:,} frames)" if samples else "")


def _number(value: float, spec: str) -> str:
    return spec.format(value) if math.isfinite(value) else "-"
