"""Live numbers: the connection badge, the reader's counters, the link diagnosis (bytes in, share that
parses) and per-gyro statistics of the view."""

from __future__ import annotations

import math
from collections.abc import Sequence

from PySide6.QtCore import Qt
from PySide6.QtGui import QFont
from PySide6.QtWidgets import QFrame, QGridLayout, QGroupBox, QLabel, QScrollArea, QVBoxLayout, QWidget

from vgyro_gui.acquisition.serial_source import LinkDiagnosis, SourceStats
from vgyro_gui.gui.widgets.palette import gyro_colour

#: state -> (badge text, background, foreground)
BADGES = {
    "disconnected": ("DISCONNECTED", "#6b6b6b", "#ffffff"),
    "connecting": ("CONNECTING...", "#1565c0", "#ffffff"),
    "connected": ("CONNECTED", "#2e7d32", "#ffffff"),
    "reconnecting": ("RECONNECTING...", "#f9a825", "#1a1a1a"),
    "stopped": ("DISCONNECTED", "#6b6b6b", "#ffffff"),
    "no_frames": ("receiving data but no valid frames: check format/baud", "#ff8f00", "#1a1a1a"),
}
COUNTERS = (
    ("frames", "Frames"),
    ("rate_hz", "Frame rate"),
    ("dropped", "Dropped"),
    ("parse_errors", "Parse errors"),
    ("checksum_errors", "Checksum errors"),
    ("reconnects", "Reconnects"),
)
#: the link diagnosis rows: key -> label
LINK_ROWS = (("bytes", "Bytes received"), ("share", "Bytes that parse"))
#: height of the per-gyro table before it scrolls, px
GYRO_TABLE_HEIGHT = 170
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
        self.badge.setWordWrap(True)
        self.port_label = QLabel("")
        self.port_label.setWordWrap(True)
        self.port_label.setStyleSheet("color: #555;")

        counters = QGridLayout()
        counters.setVerticalSpacing(2)
        self.counter_labels: dict[str, QLabel] = {}
        for row, (key, text) in enumerate(COUNTERS + LINK_ROWS):
            value = QLabel("-")
            value.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
            value.setTextInteractionFlags(Qt.TextSelectableByMouse)
            counters.addWidget(QLabel(text), row, 0)
            counters.addWidget(value, row, 1)
            self.counter_labels[key] = value
        self.counter_labels["share"].setToolTip(
            "Of the bytes read, the share that were part of a valid frame: near 100 % when the format "
            "and baud rate are right"
        )

        line = QFrame()
        line.setFrameShape(QFrame.HLine)
        line.setStyleSheet("color: #ccc;")
        self._gyro_box = QWidget()
        self._gyros = QGridLayout(self._gyro_box)
        self._gyros.setContentsMargins(0, 0, 4, 0)
        self._gyros.setVerticalSpacing(2)
        self.gyro_scroll = QScrollArea()
        self.gyro_scroll.setWidgetResizable(True)
        self.gyro_scroll.setFrameShape(QScrollArea.NoFrame)
        self.gyro_scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.gyro_scroll.setWidget(self._gyro_box)
        self.gyro_labels: list[list[QLabel]] = []
        self.set_channels([f"gyro{i + 1}" for i in range(n_gyros)])
        self.window_label = QLabel("")
        self.window_label.setStyleSheet("color: #555;")

        layout = QVBoxLayout(self)
        layout.addWidget(self.badge)
        layout.addWidget(self.port_label)
        layout.addLayout(counters)
        layout.addWidget(line)
        layout.addWidget(self.gyro_scroll)
        layout.addWidget(self.window_label)
        self._no_frames = False
        self.set_state("disconnected")

    def set_channels(self, names: list[str]) -> None:
        """One row of statistics per gyro called ``names`` (the table scrolls beyond a dozen)."""
        while self._gyros.count():
            self._gyros.takeAt(0).widget().deleteLater()
        for col, text in enumerate(("In view", "Hz", "mean deg/s", "1σ deg/s")):
            header = QLabel(f"<b>{text}</b>")
            header.setAlignment(Qt.AlignRight if col else Qt.AlignLeft)
            self._gyros.addWidget(header, 0, col)
        self.gyro_labels = []
        for i, gyro in enumerate(names):
            name = QLabel(f"<span style='color:{gyro_colour(i)}'>&#9632;</span> {gyro}")
            self._gyros.addWidget(name, i + 1, 0)
            cells = []
            for col in (1, 2, 3):
                cell = QLabel("-")
                cell.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
                cell.setTextInteractionFlags(Qt.TextSelectableByMouse)
                self._gyros.addWidget(cell, i + 1, col)
                cells.append(cell)
            self.gyro_labels.append(cells)
        rows = len(names) + 1
        self.gyro_scroll.setFixedHeight(min(GYRO_TABLE_HEIGHT, 8 + rows * (self.fontMetrics().height() + 2)))

    @property
    def state(self) -> str:
        """The state shown: disconnected, connecting, connected or reconnecting."""
        return self._state

    def set_state(self, state: str, port: str = "") -> None:
        """Show ``state`` in the badge (``port``: the path, shown under it); "connected" shows as
        "no_frames" while :meth:`set_diagnosis` says bytes arrive but no valid frame."""
        self._state = "disconnected" if state == "stopped" else state
        if state == "connected" and self._no_frames:
            self._state = state = "no_frames"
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
        for key, _ in COUNTERS:
            label = self.counter_labels[key]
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

    def set_diagnosis(self, diagnosis: LinkDiagnosis | None, port: str = "") -> None:
        """Bytes received and the share that parse; the badge turns amber while bytes arrive but no
        valid frame has come for 2 s (wrong format or baud rate)."""
        if diagnosis is None:
            self._no_frames = False
            for key, _ in LINK_ROWS:
                self.counter_labels[key].setText("-")
                self.counter_labels[key].setStyleSheet("")
            return
        self.counter_labels["bytes"].setText(f"{diagnosis.bytes_received:,}")
        share = diagnosis.parsed_share
        label = self.counter_labels["share"]
        label.setText("-" if share is None else f"{100 * share:.1f} %")
        label.setStyleSheet("color: #c62828; font-weight: bold;" if share is not None and share < 0.9 else "")
        if diagnosis.no_valid_frames != self._no_frames:
            self._no_frames = diagnosis.no_valid_frames
            if self._state in ("connected", "no_frames"):
                self.set_state("connected", port)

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
