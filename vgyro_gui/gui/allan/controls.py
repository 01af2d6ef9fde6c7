"""The Allan tab's analysis controls: sample range on a drift plot, detrend, tau grid, rate, units,
and what the file holds (rate, angle or delta-angle, and in which unit: a change re-reads the file).

:class:`AllanControls` turns the widgets into a :class:`~vgyro_gui.workspace.selection.AnalysisRequest`
(a frozen dataclass) and says when it changed.
The drift plot draws block means only (at most :data:`DRIFT_POINTS` per gyro), so a 10^7-sample
file costs one reshape and a mean, never a 10^7-point curve.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.correlation import PAPER_DETREND_ORDER
from vgyro_gui.core.preprocess import ANGLE_UNITS, DATA_TYPES, RATE_UNITS, angle_unit
from vgyro_gui.gui.allan.spike_marks import SpikeMarks
from vgyro_gui.gui.widgets.allan_plot import UNIT_SCALE
from vgyro_gui.workspace.selection import AnalysisRequest

#: most block means drawn per gyro in the drift plot
DRIFT_POINTS = 600
DETREND_CHOICES = (None, 0, 1, 2, 3, 4, 5)
DETREND_HINT = "Detrending also removes rate random walk (K) and rate ramp (R): leave it off to measure them."
#: the rate unit an angle unit becomes when the file is said to hold rates
RATE_UNIT_OF_ANGLE = {"deg": "deg/s", "rad": "rad/s"}
FORMAT_HINT = (
    "How the file's columns are read (a change reads the file again): rate as is; angle integrated "
    "(differenced to rate); delta-angle per-sample increments (times the sample rate)"
)


def drift_preview(
    t: np.ndarray, gyros: np.ndarray, points: int = DRIFT_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """Block means ``(t [s], rates (points, n) [deg/s])`` of at most ``points`` blocks."""
    block = max(1, len(t) // points)
    count = len(t) // block
    if count == 0:
        return t[:0], gyros[:0]
    shaped = gyros[: count * block].reshape(count, block, -1)
    return t[: count * block].reshape(count, block).mean(axis=1), shaped.mean(axis=1)


class AllanControls(QWidget):
    """Widgets that set the analysis; ``request_changed`` when it must run again, ``units_changed``
    (the display unit), ``file_format_changed(units, data_type)`` when the user says the file holds
    something else (``units`` one of RATE_UNITS for rate, ANGLE_UNITS otherwise)."""

    request_changed = Signal()
    units_changed = Signal(str)
    file_format_changed = Signal(str, str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._t_span: tuple[float, float] | None = None
        self._drift_data: tuple[np.ndarray, np.ndarray] | None = None
        self._whole = True
        self._build_data_group()
        self._build_allan_group()
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.data_group)
        layout.addWidget(self.allan_group)

    def _build_data_group(self) -> None:
        self.drift = pg.PlotWidget(background="w")
        self.drift.setMinimumHeight(120)
        self.drift.setMaximumHeight(160)
        self.drift.setMouseEnabled(x=False, y=False)
        self.drift.hideButtons()
        self.drift.showGrid(x=True, y=True, alpha=0.2)
        self.drift.setLabel("bottom", "t [s]")
        for name in ("left", "bottom"):
            self.drift.getAxis(name).setTextPen("#222222")
            self.drift.getAxis(name).setPen("#333333")
            self.drift.getAxis(name).enableAutoSIPrefix(False)  # "(x0.001)" read as a wrong scale
        self.range_region = pg.LinearRegionItem((0.0, 1.0), brush=(70, 130, 180, 35))
        self.range_region.setZValue(10)
        self.range_region.sigRegionChangeFinished.connect(self._range_moved)
        self.drift.addItem(self.range_region)
        self._drift_curves: list[pg.PlotDataItem] = []
        self.range_label = QLabel("no recording")
        self.range_label.setWordWrap(True)
        self.whole_button = QPushButton("Whole record")
        self.whole_button.setToolTip("Analyse every sample (gaps are skipped as missing samples)")
        self.whole_button.clicked.connect(self.use_whole_record)
        row = QHBoxLayout()
        row.addWidget(self.range_label, 1)
        row.addWidget(self.whole_button)
        self.rate = QDoubleSpinBox(decimals=3, minimum=0.001, maximum=1e6, suffix=" Hz", value=100.0)
        self.rate.setToolTip("Sample rate used for tau = m / rate (the file's rate unless you change it)")
        self.rate.editingFinished.connect(self.request_changed.emit)
        self.data_group = QGroupBox("Data")
        box = QVBoxLayout(self.data_group)
        hint = QLabel("Drift (block means). Drag the blue range to analyse part of the record.")
        hint.setWordWrap(True)
        hint.setStyleSheet("color: #666666; font-size: 11px;")
        box.addWidget(hint)
        box.addWidget(self.drift)
        self.spike_marks = SpikeMarks(self.drift)
        self.despike = QCheckBox("Remove spikes")
        self.despike.setToolTip("Treat the spikes found (red marks) as missing samples of their gyro")
        self.despike.toggled.connect(lambda _on: self.request_changed.emit())
        box.addLayout(row)
        box.addWidget(self.despike)  # its own row: beside the range it pushed "Whole record" out of view
        form = QFormLayout()
        form.addRow("File holds", self._build_format_row())
        form.addRow("Sample rate", self.rate)
        box.addLayout(form)

    def _build_format_row(self) -> QHBoxLayout:
        self.data_type = QComboBox()
        self.data_type.addItems(list(DATA_TYPES))
        self.file_units = QComboBox()
        self.file_units.addItems(list(RATE_UNITS))
        for combo in (self.data_type, self.file_units):
            combo.setToolTip(FORMAT_HINT)
            combo.setEnabled(False)
        self.data_type.currentTextChanged.connect(self._data_type_changed)
        self.file_units.currentTextChanged.connect(self._file_units_changed)
        row = QHBoxLayout()
        row.addWidget(self.data_type, 1)
        row.addWidget(QLabel("in"))
        row.addWidget(self.file_units, 1)
        return row

    def _build_allan_group(self) -> None:
        self.detrend = QComboBox()
        for order in DETREND_CHOICES:
            label = (
                "none"
                if order is None
                else f"order {order}" + (": cubic (paper)" if order == PAPER_DETREND_ORDER else "")
            )
            self.detrend.addItem(label, order)
        self.detrend.currentIndexChanged.connect(self._detrend_changed)
        self.detrend.setToolTip(
            "Polynomial removed from each gyro before the Allan deviation (none by default)"
        )
        self.paper_button = QPushButton("Cubic (paper)")
        self.paper_button.setToolTip("Remove a 3rd-order polynomial first, as the paper does")
        self.paper_button.clicked.connect(lambda: self.set_detrend(PAPER_DETREND_ORDER))
        detrend_row = QHBoxLayout()
        detrend_row.addWidget(self.detrend, 1)
        detrend_row.addWidget(self.paper_button)
        self.detrend_note = QLabel(DETREND_HINT)
        self.detrend_note.setWordWrap(True)
        self.grid = QComboBox()
        for label, key in (
            ("octave", "octave"),
            ("decade (1, 2, 4)", "decade"),
            ("log", "log"),
        ):
            self.grid.addItem(label, key)
        self.grid.setToolTip(
            "The averaging times τ: octave (τ doubles), decade (1, 2, 4 x 10^k) or a log grid with\n"
            "a chosen number of points per decade"
        )
        self.per_decade = QSpinBox(minimum=2, maximum=50, value=10, suffix=" /dec")
        self.per_decade.setToolTip("Points per decade of the log grid")
        self.per_decade.setEnabled(False)
        self.grid.currentIndexChanged.connect(self._grid_changed)
        self.per_decade.editingFinished.connect(self.request_changed.emit)
        grid_row = QHBoxLayout()
        grid_row.addWidget(self.grid, 1)
        grid_row.addWidget(self.per_decade)
        self.units = QComboBox()
        self.units.addItems(list(UNIT_SCALE))
        self.units.currentTextChanged.connect(self._units_changed)
        self.units.setToolTip("Unit of the σ axis and of the plot's read-out (the coefficients keep theirs)")
        self.allan_group = QGroupBox("Allan deviation")
        form = QFormLayout(self.allan_group)
        form.addRow("Detrend", detrend_row)
        form.addRow(self.detrend_note)
        form.addRow("Tau grid", grid_row)
        form.addRow("Plot units", self.units)
        self._detrend_changed()

    # ------------------------------------------------------------ public API
    def request(self) -> AnalysisRequest:
        """The analysis the widgets ask for."""
        grid = self.grid.currentData()
        taus = f"log:{self.per_decade.value()}" if grid == "log" else grid
        start, stop = (None, None) if self._whole else self.sample_range()
        return AnalysisRequest(
            taus, self.detrend.currentData(), self.rate.value(), start, stop, self.despike.isChecked()
        )

    @property
    def unit(self) -> str:
        return self.units.currentText()

    def sample_range(self) -> tuple[float, float]:
        """The selected range [s]."""
        lo, hi = self.range_region.getRegion()
        return float(lo), float(hi)

    def set_recording(self, recording, new_file: bool, colors: list) -> None:
        """Draw ``recording``'s drift and show what it was read as; a new file resets the range and
        the rate, a grown one keeps them."""
        t0, t1 = float(recording.t[0]), float(recording.t[-1])
        self._t_span = (t0, t1)
        if new_file:
            self._whole = True
            self.rate.setValue(recording.rate_hz)
        self.range_region.blockSignals(True)
        self.range_region.setBounds((t0, t1))
        if self._whole:
            self.range_region.setRegion((t0, t1))
        self.range_region.blockSignals(False)
        t, means = drift_preview(recording.t, recording.gyros)
        for item in self._drift_curves:
            self.drift.removeItem(item)
        self._drift_curves = [
            self.drift.plot(t, means[:, i] * UNIT_SCALE[self.unit], pen=pg.mkPen(colors[i], width=1))
            for i in range(means.shape[1])
        ]
        self._drift_data = (t, means)
        self.drift.setLabel("left", f"rate [{self.unit}]")
        self._update_range_label()
        self.show_file_format(recording.units, recording.data_type, recording.path is not None)

    def show_spikes(self, quality) -> None:
        """Mark the spikes of an analysis' ``DataQuality`` on the drift plot (None: clear)."""
        self.spike_marks.set_scale(UNIT_SCALE[self.unit])
        self.spike_marks.show(quality, self._drift_data)

    def file_format(self) -> tuple[str, str]:
        """``(units, data_type)`` the selector shows."""
        return self.file_units.currentText(), self.data_type.currentText()

    def show_file_format(self, units: str, data_type: str, editable: bool) -> None:
        """Show what a recording was read as (``Recording.units``, ``.data_type``), without
        ``file_format_changed``; ``editable`` False (a live recording, no file) disables the selector."""
        unit = units if data_type == "rate" else angle_unit(units)
        for combo in (self.data_type, self.file_units):
            combo.blockSignals(True)
        self.data_type.setCurrentText(data_type)
        self._fill_units(data_type, unit)
        for combo in (self.data_type, self.file_units):
            combo.blockSignals(False)
            combo.setEnabled(editable)
            combo.setToolTip(FORMAT_HINT if editable else "A live recording: rates in deg/s")

    def set_detrend(self, order: int | None) -> None:
        self.detrend.setCurrentIndex(DETREND_CHOICES.index(order))

    def set_grid(self, grid: str, per_decade: int = 10) -> None:
        """``grid`` "octave", "decade" or "log" (with ``per_decade`` points)."""
        self.per_decade.setValue(per_decade)
        self.grid.setCurrentIndex(self.grid.findData(grid))
        self.request_changed.emit()

    def set_sample_range(self, t_start: float, t_stop: float) -> None:
        """Analyse ``t_start``..``t_stop`` [s] only (as if the range had been dragged there)."""
        self.range_region.setRegion((t_start, t_stop))

    def use_whole_record(self) -> None:
        if self._t_span is not None:
            self.range_region.setRegion(self._t_span)

    def session_state(self) -> dict:
        """The settings, JSON-ready: taus, detrend_order, rate_hz [Hz], units, sample_range [s] or None,
        despike."""
        r = self.request()
        whole = r.t_start is None
        return {
            "taus": r.taus,
            "detrend_order": r.detrend_order,
            "rate_hz": r.rate_hz,
            "units": self.unit,
            "sample_range": None if whole else {"t_start_s": r.t_start, "t_stop_s": r.t_stop},
            "despike": r.despike,
        }

    def restore_session(self, state: dict) -> None:
        """Set the widgets from :meth:`session_state` (after :meth:`set_recording`); unknown choices
        (a grid or unit this version lacks) leave the widget as it is."""
        if state["detrend_order"] in DETREND_CHOICES:
            self.set_detrend(state["detrend_order"])
        grid, _, per_decade = state["taus"].partition(":")
        if self.grid.findData(grid) >= 0:
            self.set_grid(grid, int(per_decade) if per_decade.isdigit() else self.per_decade.value())
        self.rate.setValue(state["rate_hz"])
        if self.units.findText(state["units"]) >= 0:
            self.units.setCurrentText(state["units"])
        self.despike.setChecked(bool(state.get("despike", False)))  # absent in older sessions
        if state["sample_range"] is not None:
            self.set_sample_range(state["sample_range"]["t_start_s"], state["sample_range"]["t_stop_s"])

    # ------------------------------------------------------------- internals
    def _range_moved(self) -> None:
        lo, hi = self.sample_range()
        span = self._t_span or (lo, hi)
        self._whole = lo <= span[0] and hi >= span[1]
        self._update_range_label()
        self.request_changed.emit()

    def _update_range_label(self) -> None:
        lo, hi = self.sample_range()
        which = "whole record" if self._whole else "selected"
        self.range_label.setText(f"{which}: t = {lo:.6g} to {hi:.6g} s ({hi - lo:.6g} s)")

    def _detrend_changed(self) -> None:
        on = self.detrend.currentData() is not None
        color = "#b35c00" if on else "#666666"
        self.detrend_note.setStyleSheet(f"color: {color}; font-size: 11px;")
        self.request_changed.emit()

    def _grid_changed(self) -> None:
        self.per_decade.setEnabled(self.grid.currentData() == "log")
        self.request_changed.emit()

    def _fill_units(self, data_type: str, unit: str) -> None:
        """List the units ``data_type`` may be in, with ``unit`` chosen (signals blocked by the caller)."""
        self.file_units.clear()
        self.file_units.addItems(list(RATE_UNITS if data_type == "rate" else ANGLE_UNITS))
        self.file_units.setCurrentText(unit)

    def _data_type_changed(self, data_type: str) -> None:
        """Offer the units of the new kind (deg/s <-> deg, rad/s <-> rad) and ask for a re-read."""
        unit = self.file_units.currentText()
        if data_type == "rate":
            unit = RATE_UNIT_OF_ANGLE.get(unit, unit)
        elif unit in RATE_UNITS:
            unit = angle_unit(unit)
        self.file_units.blockSignals(True)
        self._fill_units(data_type, unit)
        self.file_units.blockSignals(False)
        self.file_format_changed.emit(*self.file_format())

    def _file_units_changed(self, unit: str) -> None:
        self.file_format_changed.emit(unit, self.data_type.currentText())

    def _units_changed(self, unit: str) -> None:
        if self._drift_curves:
            t, means = self._drift_data
            for i, item in enumerate(self._drift_curves):
                item.setData(t, means[:, i] * UNIT_SCALE[unit])
            self.drift.setLabel("left", f"rate [{unit}]")
        self.spike_marks.set_scale(UNIT_SCALE[unit])
        self.units_changed.emit(unit)
