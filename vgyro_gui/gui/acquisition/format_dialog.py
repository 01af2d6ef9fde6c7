"""The "Options…" dialog of a built-in wire format: the options ``vgyro record`` takes.

Channel count, and for ASCII the rate units, the column layout (where the device time is), the
delimiter and the time units; for binary the encoding and the int16/int32 scale. Empty fields keep
the format's default. The options are checked by
:func:`~vgyro_gui.acquisition.format_options.build_format`, the CLI's own policy, so the same
options read the same frames in both; a bad option is shown in the dialog, which stays open.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QLabel,
    QLineEdit,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.acquisition.format_options import build_format, options_of
from vgyro_gui.acquisition.protocol import RATE_UNITS
from vgyro_gui.acquisition.protocol_ascii import TIME_UNITS
from vgyro_gui.acquisition.protocol_binary import ENCODINGS
from vgyro_gui.errors import DataError

DEFAULT = "(default)"
#: option -> (label, tooltip)
LABELS = {
    "gyros": ("Gyros per frame", "How many gyro channels each frame carries (default 3)"),
    "units": ("Rate units", "The units the device sends rates in (default deg/s)"),
    "columns": ("Columns", "What each field is, e.g. seq,t,g1,g2,g3 (t: the device time) or seq,_,g1"),
    "delimiter": ("Delimiter", "The field separator (default ,)"),
    "time_units": ("Time units", "Units of a t column (default s)"),
    "encoding": ("Encoding", "How rates are sent (default float32)"),
    "scale": ("Scale, deg/s per LSB", "For int16/int32 rates: deg/s of one count (default 1)"),
}


def describe_options(options: Mapping[str, Any]) -> str:
    """``"gyros=6, encoding=int16, scale=0.01"``, or "defaults" for none."""
    return (
        ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in options.items())
        or "defaults"
    )


class FormatOptionsDialog(QDialog):
    """Options of the built-in format ``format_name`` ("ascii" or "binary"), starting from ``options``.

    After ``exec()`` accepted, :attr:`options` holds the options set (default ones left out).
    """

    def __init__(
        self,
        format_name: str,
        options: Mapping[str, Any] | None = None,
        extra: Mapping[str, Any] | None = None,
        parent: QWidget | None = None,
    ) -> None:
        super().__init__(parent)
        self.setWindowTitle(f"{format_name} format options")
        self.format_name = format_name
        self.extra = dict(extra or {})
        self.options: dict[str, Any] = dict(options or {})
        self.widgets: dict[str, QWidget] = {}
        form = QFormLayout()
        for option in options_of(format_name):
            widget = self._make(option)
            label, tip = LABELS[option]
            widget.setToolTip(tip)
            form.addRow(label, widget)
            self.widgets[option] = widget
        self.set_options(self.options)
        self.message = QLabel("")
        self.message.setWordWrap(True)
        self.message.setStyleSheet("color: #b00020")
        buttons = QDialogButtonBox(
            QDialogButtonBox.Ok | QDialogButtonBox.Cancel | QDialogButtonBox.RestoreDefaults
        )
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        buttons.button(QDialogButtonBox.RestoreDefaults).clicked.connect(lambda: self.set_options({}))
        layout = QVBoxLayout(self)
        layout.addWidget(
            QLabel(f"Empty fields keep the default; docs/wire_formats.md has the {format_name} layout.")
        )
        layout.addLayout(form)
        layout.addWidget(self.message)
        layout.addWidget(buttons)

    @staticmethod
    def _make(option: str) -> QWidget:
        if option == "gyros":
            box = QSpinBox()
            box.setRange(0, 64)
            box.setSpecialValueText(DEFAULT)  # 0: the default
            return box
        if option == "scale":
            box = QDoubleSpinBox()
            box.setDecimals(9)
            box.setRange(0.0, 1e6)
            box.setSpecialValueText(DEFAULT)
            return box
        if option in ("units", "time_units", "encoding"):
            box = QComboBox()
            box.addItem(DEFAULT, None)
            for name in {"units": RATE_UNITS, "time_units": TIME_UNITS, "encoding": ENCODINGS}[option]:
                box.addItem(name, name)
            return box
        edit = QLineEdit()
        edit.setPlaceholderText(DEFAULT)
        return edit

    def set_options(self, options: Mapping[str, Any]) -> None:
        """Show ``options`` (the others at their defaults)."""
        for option, widget in self.widgets.items():
            value = options.get(option)
            if isinstance(widget, (QSpinBox, QDoubleSpinBox)):
                widget.setValue(widget.minimum() if value is None else value)
            elif isinstance(widget, QComboBox):
                widget.setCurrentIndex(max(0, widget.findData(value)))
            else:
                widget.setText("" if value is None else str(value))

    def chosen(self) -> dict[str, Any]:
        """The options the widgets show (those at their default left out)."""
        out: dict[str, Any] = {}
        for option, widget in self.widgets.items():
            if isinstance(widget, (QSpinBox, QDoubleSpinBox)):
                value = None if widget.value() == widget.minimum() else widget.value()
            elif isinstance(widget, QComboBox):
                value = widget.currentData()
            else:
                value = widget.text().strip() or None
            if value is not None:
                out[option] = value
        return out

    def accept(self) -> None:
        """Keep the options if the format accepts them; else say why and stay open."""
        chosen = self.chosen()
        try:
            build_format(self.format_name, chosen, extra=self.extra)
        except DataError as exc:
            self.message.setText(str(exc))
            return
        self.options = chosen
        super().accept()
