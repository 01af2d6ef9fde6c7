"""The source picker: a serial port (refreshable list, with descriptions) or the simulated array.

The operator chooses the port, its settings (baud, data bits, parity, stop bits, flow control), the
wire format (a built-in one's options, as ``vgyro record`` takes them, with "Options…") and the
nominal frame rate, then presses Connect. The format list holds the built-in
formats, the frame descriptions shipped with vgyro (``resources/frames``), those loaded before, and
"Load description…" (a TOML or JSON file, see docs/wire_formats.md). The simulated array speaks
whichever is chosen. The choice is kept in QSettings (``acquisition/...``) when a connection is made
and restored at start-up.

The rate belongs to the source: choosing a format sets the rate to the format's (a description's
``rate_hz``, else :data:`~vgyro_gui.workspace.live_state.DEFAULT_RATE_HZ`, as ``vgyro record``), and
choosing another port does the same, so a rate typed for one device never carries over to the next
(a 100 Hz device read at a 62.5 Hz board's rate had every time, and coefficient, off by 1.6).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from PySide6.QtCore import QSettings, Signal
from PySide6.QtWidgets import (
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSizePolicy,
    QToolButton,
    QWidget,
)

from vgyro_gui.acquisition.frame_spec import load_frame_spec, shipped_descriptions
from vgyro_gui.acquisition.live_session import WIRE_FORMATS, SourceChoice
from vgyro_gui.acquisition.ports import BYTESIZES, PARITIES, STOPBITS, PortSettings, available_ports
from vgyro_gui.errors import DataError
from vgyro_gui.gui.acquisition.format_dialog import FormatOptionsDialog, describe_options
from vgyro_gui.workspace.live_state import DEFAULT_RATE_HZ

SIMULATED_LABEL = "Simulated array (built-in)"
SIMULATED_TIP = "The built-in simulated array, read through a pseudo-terminal, speaking the chosen format"
LOAD_LABEL = "Load description…"
DESCRIPTION_FILTER = "Frame descriptions (*.toml *.json);;All files (*)"
BAUD_RATES = (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)
FLOW_CONTROL = {"none": (False, False), "RTS/CTS": (True, False), "XON/XOFF": (False, True)}
SETTINGS_GROUP = "acquisition"
CONNECT_STYLE = "QPushButton { background: #2e7d32; color: white; font-weight: bold; }"


class SourcePanel(QGroupBox):
    """Port or simulated array, port settings, wire format, rate, and the Connect button.

    Signals
    -------
    connect_clicked()
        Connect was pressed (read the choice with :meth:`choice`).
    disconnect_clicked()
        Disconnect was pressed.
    error(str)
        A frame description could not be loaded (the message names the file and the key).
    """

    connect_clicked = Signal()
    disconnect_clicked = Signal()
    error = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__("Source", parent)
        self._connected = False
        self.port_box = QComboBox()
        self.port_box.setEditable(True)
        self.port_box.setInsertPolicy(QComboBox.NoInsert)
        self.port_box.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Fixed)
        self.port_box.setMinimumContentsLength(24)
        self.port_box.setToolTip("A serial port of this machine, a path typed in, or the simulated array")
        self.port_box.currentIndexChanged.connect(self._update_enabled)
        self.port_box.editTextChanged.connect(self._update_enabled)
        self._rate_port: str | None = None  # the port the rate shown was set for
        self.port_box.currentIndexChanged.connect(self._port_changed)
        self.port_box.editTextChanged.connect(self._port_changed)
        self.refresh_button = QToolButton()
        self.refresh_button.setText("Refresh")
        self.refresh_button.setToolTip("List the serial ports again (after plugging a device in)")
        self.refresh_button.clicked.connect(self.refresh_ports)

        self.format_box = QComboBox()
        # as narrow as 24 characters (longer names elided) so the panel fits a 1024-px window
        self.format_box.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.format_box.setMinimumContentsLength(24)
        self.format_box.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Fixed)
        self.format_box.setToolTip(
            "A built-in format, a frame description, or Load description… for a TOML/JSON file"
        )
        for key, (label, _, _) in WIRE_FORMATS.items():
            self.format_box.addItem(label, key)
        self.format_box.insertSeparator(self.format_box.count())
        for path in shipped_descriptions():
            self._add_description(str(path))
        self.format_box.addItem(LOAD_LABEL, LOAD_LABEL)
        self._format_index = 0
        self.format_box.activated.connect(self._format_activated)
        self.format_box.currentIndexChanged.connect(self._update_options_button)
        self._format_options: dict[str, dict[str, Any]] = {}  # per built-in format: "ascii", "binary"
        self.options_button = QToolButton()
        self.options_button.setText("Options…")
        self.options_button.clicked.connect(self.edit_format_options)
        self.rate_box = QDoubleSpinBox()
        self.rate_box.setRange(1.0, 10000.0)
        self.rate_box.setDecimals(1)
        self.rate_box.setSuffix(" Hz")
        self.rate_box.setValue(DEFAULT_RATE_HZ)
        self.rate_box.setToolTip("Nominal frame rate: times are sequence number / rate")

        self.baud_box = QComboBox()
        self.baud_box.setEditable(True)
        for baud in BAUD_RATES:
            self.baud_box.addItem(str(baud))
        self.bytesize_box = _combo([str(b) for b in BYTESIZES])
        self.parity_box = _combo(list(PARITIES))
        self.stopbits_box = _combo([f"{s:g}" for s in STOPBITS])
        self.flow_box = _combo(list(FLOW_CONTROL))

        self.connect_button = QPushButton("Connect")
        self.connect_button.setMinimumWidth(130)
        self.connect_button.setMinimumHeight(34)
        self.connect_button.setDefault(True)
        self.connect_button.clicked.connect(self._clicked)

        # three rows (port; format and rate; serial settings) so the panel fits a 1024-px window
        port_row = QHBoxLayout()
        port_row.addWidget(self.port_box, 1)
        port_row.addWidget(self.refresh_button)
        format_row = QHBoxLayout()
        format_row.addWidget(self.format_box, 1)
        format_row.addWidget(self.options_button)
        format_row.addSpacing(12)
        format_row.addWidget(QLabel("Rate"))
        format_row.addWidget(self.rate_box)
        row = QHBoxLayout()
        self._port_widgets: list[QWidget] = []
        for text, box in (
            ("Baud", self.baud_box), ("Data bits", self.bytesize_box), ("Parity", self.parity_box),
            ("Stop bits", self.stopbits_box), ("Flow control", self.flow_box),
        ):  # fmt: skip
            label = QLabel(text)
            row.addWidget(label)
            row.addWidget(box)
            row.addSpacing(10)
            self._port_widgets += [label, box]
        row.addStretch(1)
        grid = QGridLayout(self)
        grid.setHorizontalSpacing(8)
        grid.setVerticalSpacing(4)
        for i, (text, layout) in enumerate((("Port", port_row), ("Format", format_row), ("Serial", row))):
            grid.addWidget(QLabel(text), i, 0)
            grid.addLayout(layout, i, 1)
        grid.addWidget(self.connect_button, 0, 2, 3, 1)
        grid.setColumnStretch(1, 1)
        self.refresh_ports()
        self.restore()
        self.set_connected(False)

    # -- the choice ---------------------------------------------------------------------------------

    def refresh_ports(self) -> None:
        """List the serial ports again, keeping the current selection when it is still there."""
        current = self.current_port()
        self.port_box.blockSignals(True)
        self.port_box.clear()
        self.port_box.addItem(SIMULATED_LABEL, None)
        self.port_box.setItemData(0, SIMULATED_TIP, 3)  # Qt.ToolTipRole
        for info in available_ports():
            self.port_box.addItem(info.label, info.device)
            self.port_box.setItemData(self.port_box.count() - 1, info.hwid, 3)  # Qt.ToolTipRole
        self.port_box.blockSignals(False)
        self.select_port(current)

    def select_port(self, port: str | None) -> None:
        """Select ``port`` (a path; listed or not) or the simulated array (None)."""
        index = self.port_box.findData(port) if port else 0
        if index >= 0:
            self.port_box.setCurrentIndex(index)
        else:
            self.port_box.setEditText(port or "")
        self.port_box.lineEdit().setCursorPosition(0)  # a long name shows its start, not its end
        self._update_enabled()

    def current_port(self) -> str | None:
        """The chosen device path, or None for the simulated array."""
        text = self.port_box.currentText().strip()
        index = self.port_box.currentIndex()
        if index >= 0 and text == self.port_box.itemText(index):
            return self.port_box.itemData(index)
        return text or None

    def choice(self) -> SourceChoice:
        """What the operator chose (raises ``DataError`` for a baud rate that is not a number)."""
        baud_text = self.baud_box.currentText().strip()
        if not baud_text.isdigit():
            raise DataError(f"port settings: baud rate {baud_text!r} is not a whole number")
        rtscts, xonxoff = FLOW_CONTROL[self.flow_box.currentText()]
        settings = PortSettings(
            baud=int(baud_text),
            bytesize=int(self.bytesize_box.currentText()),
            parity=self.parity_box.currentText(),
            stopbits=float(self.stopbits_box.currentText()),
            rtscts=rtscts,
            xonxoff=xonxoff,
        )
        data = self.format_box.currentData()
        key, spec = (data, None) if data in WIRE_FORMATS else ("ascii", data)
        options = () if spec else tuple(self.format_options(key).items())
        return SourceChoice(self.current_port(), settings, key, self.rate_box.value(), spec, options)

    # -- built-in format options -------------------------------------------------------------------

    def format_options(self, key: str | None = None) -> dict[str, Any]:
        """The options set for the built-in format ``key`` (default: the one chosen); {} for none."""
        key = self.format_box.currentData() if key is None else key
        if key not in WIRE_FORMATS:
            return {}
        return dict(self._format_options.get(WIRE_FORMATS[key][1], {}))

    def set_format_options(self, key: str, options: dict[str, Any]) -> None:
        """Use ``options`` for the built-in format ``key`` (and its variants: ASCII with *hh)."""
        self._format_options[WIRE_FORMATS[key][1]] = dict(options)
        self._update_options_button()

    def edit_format_options(self) -> None:
        """The Options… dialog of the chosen built-in format."""
        key = self.format_box.currentData()
        if key not in WIRE_FORMATS:
            return
        _, name, extra = WIRE_FORMATS[key]
        dialog = FormatOptionsDialog(name, self.format_options(key), extra, self)
        if dialog.exec():
            self.set_format_options(key, dialog.options)

    def _update_options_button(self, *args: object) -> None:
        key = self.format_box.currentData()
        builtin = key in WIRE_FORMATS
        self.options_button.setEnabled(builtin and not self._connected)
        self.options_button.setToolTip(
            f"Options of the {WIRE_FORMATS[key][1]} format (as vgyro record takes them): "
            f"{describe_options(self.format_options(key))}"
            if builtin
            else "A frame description says how its frames look: no options"
        )

    # -- frame descriptions ----------------------------------------------------------------------

    def load_description(self, path: str) -> bool:
        """Check the description ``path``, list it and choose it (its ``rate_hz`` fills the rate);
        False (and ``error``) if it is malformed: the choice does not change."""
        try:
            spec = load_frame_spec(path)
        except DataError as exc:
            self.error.emit(str(exc))
            self.format_box.setCurrentIndex(self._format_index)
            return False
        index = self.format_box.findData(path)
        if index < 0:
            index = self._add_description(path, spec.name)
        self._select_format(index)
        self.rate_box.setValue(spec.rate_hz or DEFAULT_RATE_HZ)
        return True

    def _add_description(self, path: str, name: str | None = None) -> int:
        """List the description ``path`` above "Load description…"; returns its index."""
        if name is None:
            try:
                name = load_frame_spec(path).name
            except DataError:
                name = "(unreadable)"
        index = self.format_box.findData(LOAD_LABEL)
        index = self.format_box.count() if index < 0 else index
        self.format_box.insertItem(index, f"{name}  [{Path(path).name}]", path)
        self.format_box.setItemData(index, path, 3)  # Qt.ToolTipRole: the full path
        return index

    def _select_format(self, index: int) -> None:
        self.format_box.setCurrentIndex(index)
        self._format_index = index

    def _format_activated(self, index: int) -> None:
        data = self.format_box.itemData(index)
        if data == LOAD_LABEL:
            path, _ = QFileDialog.getOpenFileName(self, "Load a frame description", "", DESCRIPTION_FILTER)
            if not path or not self.load_description(path):
                self.format_box.setCurrentIndex(self._format_index)
        elif data in WIRE_FORMATS:
            self._select_format(index)
            self.rate_box.setValue(DEFAULT_RATE_HZ)
        else:
            self.load_description(data)  # checked again: the file may have changed

    def set_choice(self, choice: SourceChoice) -> None:
        """Show ``choice`` in the widgets."""
        self.select_port(choice.port)
        if choice.frame_spec:
            index = self.format_box.findData(choice.frame_spec)
            self._select_format(index if index >= 0 else self._add_description(choice.frame_spec))
        else:
            self._select_format(max(0, self.format_box.findData(choice.wire_format)))
            self.set_format_options(choice.wire_format, dict(choice.format_options))
        self.rate_box.setValue(choice.rate_hz)
        s = choice.settings
        self.baud_box.setEditText(str(s.baud))
        self.bytesize_box.setCurrentText(str(s.bytesize))
        self.parity_box.setCurrentText(s.parity)
        self.stopbits_box.setCurrentText(f"{s.stopbits:g}")
        flow = next((k for k, v in FLOW_CONTROL.items() if v == (s.rtscts, s.xonxoff)), "none")
        self.flow_box.setCurrentText(flow)

    # -- state ---------------------------------------------------------------------------------------

    def set_connected(self, connected: bool) -> None:
        """Lock the choice while connected; the button becomes Disconnect."""
        self._connected = connected
        self.connect_button.setText("Disconnect" if connected else "Connect")
        self.connect_button.setStyleSheet("" if connected else CONNECT_STYLE)
        for widget in (self.port_box, self.refresh_button, self.format_box, self.rate_box):
            widget.setEnabled(not connected)
        self._update_enabled()
        self._update_options_button()

    def set_connecting(self, connecting: bool) -> None:
        """While a connect is under way (True): Connect says so and waits, the choice locked; False:
        as :meth:`set_connected` left them."""
        self.connect_button.setEnabled(not connecting)
        if connecting:
            self.connect_button.setText("Connecting...")
            locked = (self.port_box, self.refresh_button, self.format_box, self.rate_box, self.options_button)
            for widget in (*locked, *self._port_widgets):
                widget.setEnabled(False)
        else:
            self.set_connected(self._connected)

    def format_rate(self) -> float:
        """The nominal rate of the format chosen, Hz: a description's ``rate_hz``, else the default."""
        data = self.format_box.currentData()
        if data in WIRE_FORMATS or data == LOAD_LABEL:
            return DEFAULT_RATE_HZ
        try:
            return load_frame_spec(data).rate_hz or DEFAULT_RATE_HZ
        except DataError:
            return DEFAULT_RATE_HZ

    def _port_changed(self, *args: object) -> None:
        """Another port: its rate is its format's until the operator types another."""
        port = self.current_port()
        if port != self._rate_port:
            self._rate_port = port
            self.rate_box.setValue(self.format_rate())

    def _update_enabled(self, *args: object) -> None:
        serial_port = self.current_port() is not None
        for widget in self._port_widgets:
            widget.setEnabled(serial_port and not self._connected)

    def _clicked(self) -> None:
        (self.disconnect_clicked if self._connected else self.connect_clicked).emit()

    # -- settings --------------------------------------------------------------------------------------

    def save(self, choice: SourceChoice) -> None:
        """Remember ``choice`` in QSettings."""
        settings = QSettings()
        settings.beginGroup(SETTINGS_GROUP)
        settings.setValue("port", choice.port or "")
        settings.setValue("wire_format", choice.wire_format)
        # absolute: a path relative to the folder the app was started in is not found from another
        settings.setValue("frame_spec", str(Path(choice.frame_spec).resolve()) if choice.frame_spec else "")
        settings.setValue("format_options", json.dumps(dict(choice.format_options)))
        settings.setValue("rate_hz", choice.rate_hz)
        for key, value in choice.settings.to_dict().items():
            settings.setValue(key, value)
        settings.endGroup()

    def restore(self) -> None:
        """Show the choice remembered in QSettings (defaults when there is none or it is unusable)."""
        settings = QSettings()
        settings.beginGroup(SETTINGS_GROUP)
        try:
            port_settings = PortSettings(
                baud=int(settings.value("baud", PortSettings.baud)),
                bytesize=int(settings.value("bytesize", PortSettings.bytesize)),
                parity=str(settings.value("parity", PortSettings.parity)),
                stopbits=float(settings.value("stopbits", PortSettings.stopbits)),
                rtscts=_bool(settings.value("rtscts", False)),
                xonxoff=_bool(settings.value("xonxoff", False)),
            )
            wire_format = str(settings.value("wire_format", "ascii"))
            choice = SourceChoice(
                str(settings.value("port", "")) or None,
                port_settings,
                wire_format if wire_format in WIRE_FORMATS else "ascii",
                float(settings.value("rate_hz", 100.0)),
                str(settings.value("frame_spec", "")) or None,
                tuple(json.loads(str(settings.value("format_options", "{}")) or "{}").items()),
            )
        except (DataError, ValueError, TypeError, AttributeError):
            choice = SourceChoice(None)
        finally:
            settings.endGroup()
        if choice.frame_spec and not _loads(choice.frame_spec):  # moved or broken since: the built-in
            choice = replace(choice, frame_spec=None, wire_format="ascii", format_options=())
        self.set_choice(choice)


def _combo(items: list[str]) -> QComboBox:
    box = QComboBox()
    box.addItems(items)
    return box


def _loads(path: str) -> bool:
    """Whether the frame description at ``path`` is there and reads."""
    try:
        load_frame_spec(path)
    except DataError:
        return False
    return True


def _bool(value: object) -> bool:
    """QSettings' INI files give booleans back as strings."""
    return value is True or str(value).lower() in ("true", "1")
