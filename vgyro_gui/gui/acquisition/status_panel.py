"""Live numbers: the connection badge, the reader's counters, the link diagnosis (bytes in, share that
parses) and per-gyro statistics of the view.

One clock: the frame rate shown is frames per second of the plots' time axis over the view (t, the
sequence number over the rate, or the device's time), so a drop shows as a lower rate; the host
clock is checked against it apart (the tab's clock warning). A backlog flushed on Connect is its own
row, never a rate or drops. Gyros named ``NAME_x``, ``NAME_y``, ``NAME_z`` (a board of IMUs) get a
compact grid, a row per IMU and a column per axis (the mean over the 1σ, deg/s); others a row each. The table
scrolls beyond :data:`GYRO_TABLE_HEIGHT`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from PySide6.QtCore import Qt
from PySide6.QtGui import QFont
from PySide6.QtWidgets import QFrame, QGridLayout, QGroupBox, QLabel, QScrollArea, QVBoxLayout, QWidget

from vgyro_gui.acquisition.source_stats import LinkDiagnosis, SourceStats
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
    ("dropped", "Dropped"),
    ("parse_errors", "Parse errors"),
    ("checksum_errors", "Checksum errors"),
    ("reconnects", "Reconnects"),
)
#: the rows filled from elsewhere: the view's frame rate, the backlog flushed on Connect, the link
#: diagnosis
RATE_ROW = ("rate_hz", "Frame rate")
BACKLOG_ROW = ("backlog", "Backlog at connect")
LINK_ROWS = (("bytes", "Bytes received"), ("share", "Bytes that parse"))
#: a gyro name of a board of IMUs: the IMU, then the axis
AXIS_NAME = re.compile(r"^(.+)_([xyz])$")
AXES = ("x", "y", "z")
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
        for row, (key, text) in enumerate((COUNTERS[0], RATE_ROW, *COUNTERS[1:], BACKLOG_ROW, *LINK_ROWS)):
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
        self.counter_labels["rate_hz"].setToolTip(
            "Frames per second of the time axis over the view (drops lower it); the host clock is "
            "checked against the rate apart"
        )
        self.counter_labels["dropped"].setToolTip(
            "Frames that never arrived intact (the sequence counter's gaps); with the bytes the "
            "port's buffer had no room for when the window fell minutes behind"
        )
        self.counter_labels["backlog"].setToolTip(
            "What the device had queued before Connect: thrown away, not a frame, a rate or a drop"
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
        """Statistics for the gyros called ``names``: a grid per IMU for ``NAME_x/y/z`` names, else a
        row each (the table scrolls beyond :data:`GYRO_TABLE_HEIGHT`)."""
        while self._gyros.count():
            widget = self._gyros.takeAt(0).widget()
            widget.hide()  # deleteLater alone left the old labels painted under the new ones
            widget.setParent(None)
            widget.deleteLater()
        imus = imu_grid(names)
        self.grid = imus is not None
        self.gyro_labels = [[] for _ in names]
        headers = ("mean<br>1σ deg/s", *AXES) if imus else ("In view", "mean deg/s", "1σ deg/s")
        for col, text in enumerate(headers):
            header = QLabel(f"<b>{text}</b>")
            header.setAlignment(Qt.AlignRight if col else Qt.AlignLeft)
            self._gyros.addWidget(header, 0, col)
        rows = imus if imus is not None else [(name, [i]) for i, name in enumerate(names)]
        for row, (label, members) in enumerate(rows, start=1):
            colour = gyro_colour(members[0])
            self._gyros.addWidget(QLabel(f"<span style='color:{colour}'>&#9632;</span> {label}"), row, 0)
            for col, i in enumerate(members, start=1):
                for part in range(1 if imus else 2):
                    cell = QLabel("-")
                    cell.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
                    cell.setTextInteractionFlags(Qt.TextSelectableByMouse)
                    cell.setToolTip(f"{names[i]}: mean, then 1σ, deg/s" if imus else names[i])
                    self._gyros.addWidget(cell, row, col + part)
                    self.gyro_labels[i].append(cell)
        lines = 2 if imus else 1  # a grid cell holds the mean over the 1σ
        height = 8 + (len(rows) + 1) * (lines * self.fontMetrics().height() + 2)
        self.gyro_scroll.setFixedHeight(min(GYRO_TABLE_HEIGHT, height))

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
            lost = key == "dropped" and stats.lost_bytes
            label.setText(f"{value:,} ({stats.lost_bytes:,} B: buffer full)" if lost else f"{value:,}")
            alarm = key in ALARMING and value > 0
            label.setStyleSheet("color: #c62828; font-weight: bold;" if alarm else "")
        if stats is None or stats.state != "connected":
            self.counter_labels["rate_hz"].setText("-")
        backlog = self.counter_labels["backlog"]
        if stats is None or not (stats.backlog_frames or stats.flushed_bytes):
            backlog.setText("-" if stats is None else "none")
        else:
            backlog.setText(f"{stats.backlog_frames:,} frames, {stats.flushed_bytes:,} B")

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
        """Per gyro (samples, rate Hz, mean, 1-sigma in deg/s) over the ``span_s`` seconds shown; the
        rate (frames per second of the time axis, the same for every gyro) in the Frame rate row."""
        for cells, (_, _, mean, sigma) in zip(self.gyro_labels, stats):
            if self.grid:
                cells[0].setText(f"{_number(mean, '{:+.4f}')}<br>{_number(sigma, '{:.4f}')}")
            else:
                cells[0].setText(_number(mean, "{:+.4f}"))
                cells[1].setText(_number(sigma, "{:.4f}"))
        rate_hz = stats[0][1] if stats else float("nan")
        self.counter_labels["rate_hz"].setText(_number(rate_hz, "{:.1f} Hz"))
        samples = stats[0][0] if stats else 0
        self.window_label.setText(f"over the {span_s:,.1f} s shown ({samples:,} frames)" if samples else "")


def imu_grid(names: Sequence[str]) -> list[tuple[str, list[int]]] | None:
    """(IMU, the indices of its x, y, z gyros) per IMU, in order, when every name is ``IMU_x``,
    ``IMU_y`` or ``IMU_z`` and each IMU has the three, in that order; else None."""
    matches = [AXIS_NAME.match(name) for name in names]
    if len(names) < 2 * len(AXES) or not all(matches):
        return None
    imus: dict[str, list[int]] = {}
    for i, match in enumerate(matches):
        imus.setdefault(match.group(1), []).append(i)
    grid = list(imus.items())
    if any([matches[i].group(2) for i in members] != list(AXES) for _, members in grid):
        return None
    return grid


def _number(value: float, spec: str) -> str:
    return spec.format(value) if math.isfinite(value) else "-"
