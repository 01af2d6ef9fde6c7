"""The raw console: the last few kB the port delivered, as hex and text, and a line to send.

For a device that sends something, but not frames (wrong format or baud rate: the bytes show it),
and for devices that need a start command ("Send" writes a text line or hex bytes).
"""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtGui import QFontDatabase
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPlainTextEdit,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.errors import DataError

#: bytes per line of the dump
ROW = 16
#: how a typed line becomes bytes: label -> line ending (None: the line is hex bytes)
SEND_MODES = {"Text + CR LF": "\r\n", "Text + LF": "\n", "Text": "", "Hex bytes": None}


def hex_dump(data: bytes, first_offset: int = 0) -> str:
    """``offset  hex bytes  text`` lines of 16 bytes (non-printable bytes as ``.``)."""
    lines = []
    start = -(first_offset % ROW) if first_offset % ROW else 0
    for i in range(start, len(data), ROW):
        chunk = data[max(0, i) : i + ROW]
        pad = "   " * (max(0, i) - i)
        hexes = pad + " ".join(f"{b:02X}" for b in chunk)
        text = " " * (max(0, i) - i) + "".join(chr(b) if 32 <= b < 127 else "." for b in chunk)
        lines.append(f"{first_offset + i:08X}  {hexes:<{3 * ROW - 1}}  {text}")
    return "\n".join(lines)


def bytes_to_send(text: str, mode: str) -> bytes:
    """The bytes for ``text`` in ``mode`` (a key of :data:`SEND_MODES`); DataError for bad hex."""
    ending = SEND_MODES[mode]
    if ending is not None:
        return (text + ending).encode("utf-8")
    try:
        return bytes.fromhex(text.replace(",", " ").replace("0x", ""))
    except ValueError:
        raise DataError(f"send: {text!r} is not hex bytes (e.g. AA 01 FF)") from None


class RawConsole(QGroupBox):
    """The last bytes received (hex and text; "Pause" freezes the view) and a Send line.

    Signals
    -------
    send_requested(bytes)
        The user pressed Send (or Enter) with these bytes.
    error(str)
        What was typed cannot be sent (bad hex).
    """

    send_requested = Signal(bytes)
    error = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__("Raw bytes received (last 4 kB)", parent)
        self.view = QPlainTextEdit()
        self.view.setReadOnly(True)
        self.view.setLineWrapMode(QPlainTextEdit.NoWrap)
        self.view.setFont(QFontDatabase.systemFont(QFontDatabase.FixedFont))
        self.pause_box = QCheckBox("Pause")
        self.pause_box.setToolTip("Stop updating the dump (the bytes keep coming)")
        self.total_label = QLabel("")
        self.total_label.setStyleSheet("color: #555;")
        self.send_edit = QLineEdit()
        self.send_edit.setPlaceholderText("a command for the device, or hex bytes (AA 01 FF)")
        self.send_edit.returnPressed.connect(self._send)
        self.mode_box = QComboBox()
        self.mode_box.addItems(list(SEND_MODES))
        self.send_button = QPushButton("Send")
        self.send_button.clicked.connect(self._send)
        top = QHBoxLayout()
        top.addWidget(self.pause_box)
        top.addStretch(1)
        top.addWidget(self.total_label)
        bottom = QHBoxLayout()
        bottom.addWidget(self.send_edit, 1)
        bottom.addWidget(self.mode_box)
        bottom.addWidget(self.send_button)
        layout = QVBoxLayout(self)
        layout.addLayout(top)
        layout.addWidget(self.view, 1)
        layout.addLayout(bottom)
        self._shown_total = -1

    @property
    def paused(self) -> bool:
        """Whether the dump is frozen."""
        return self.pause_box.isChecked()

    def show_bytes(self, tail: bytes, total: int) -> None:
        """Show ``tail``, the last bytes of the ``total`` received (a no-op while paused or unchanged)."""
        if self.paused or total == self._shown_total:
            return
        self._shown_total = total
        self.view.setPlainText(hex_dump(tail, total - len(tail)))
        self.view.verticalScrollBar().setValue(self.view.verticalScrollBar().maximum())
        self.total_label.setText(f"{total:,} bytes received")

    def clear(self) -> None:
        """Empty the dump (a new connection)."""
        self._shown_total = -1
        self.view.clear()
        self.total_label.setText("")

    def _send(self) -> None:
        text = self.send_edit.text()
        if not text:
            return
        try:
            data = bytes_to_send(text, self.mode_box.currentText())
        except DataError as exc:
            self.error.emit(str(exc))
            return
        self.send_requested.emit(data)
