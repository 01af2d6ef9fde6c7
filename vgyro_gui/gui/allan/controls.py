"""The Allan tab's analysis controls: sample range on a drift plot (with the motion found shaded and
the operator's markers, whose stretches can be chosen as the range), the segment (every sample or the
static stretches only), the temperature compensation (enabled with a temperature channel), detrend,
tau grid, rate, units, and what the file holds (rate, angle or delta-angle, and in which unit: a
change re-reads the file), and the sensors analysed
(:attr:`AllanControls.kind`: gyros or accelerometers, shown only for a recording with accelerometer
channels; the tab places it beside its channel boxes). The drift plot and the plot units follow the
kind: rates in deg/h, deg/s or rad/s; accelerations in mg, ug or m/s^2, each axis about its mean
(gravity, 1 g on the vertical axis, would flatten the others; the analysis removes the mean too).

:class:`AllanControls` is a view of the workspace's :class:`~vgyro_gui.workspace.allan_state.AllanState`:
each edit is written into its settings, each change of them is shown (and a change of the analysis
it asks for, :meth:`~vgyro_gui.workspace.allan_state.AllanSettings.request`, says so). No number is
read back from a widget.
The drift plot draws block means only (:mod:`~vgyro_gui.gui.allan.drift_preview`: at most
``DRIFT_POINTS`` per gyro), so a 10^7-sample file costs one reshape and a mean, never a 10^7-point curve;
a file's gyros are averaged in its reading worker.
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

from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.core.correlation import PAPER_DETREND_ORDER
from vgyro_gui.core.preprocess import ANGLE_UNITS, DATA_TYPES, RATE_UNITS, angle_unit
from vgyro_gui.core.thermal import COMPENSATION_HINT, temperature_channel
from vgyro_gui.gui.allan.drift_marks import MarkerLines, MotionShading, motion_note
from vgyro_gui.gui.allan.drift_preview import drift_preview, gyro_drift
from vgyro_gui.gui.allan.drift_temperature import DriftTemperature
from vgyro_gui.gui.allan.spike_marks import SpikeMarks
from vgyro_gui.gui.widgets.allan_plot import DISPLAY_SCALE, pretty_unit
from vgyro_gui.workspace.allan_state import KIND_UNITS, AllanSettings, AllanState
from vgyro_gui.workspace.markers import marker_ranges
from vgyro_gui.workspace.selection import AnalysisRequest

DETREND_CHOICES = (None, 0, 1, 2, 3, 4, 5)
DETREND_HINT = "Detrending also removes rate random walk (K) and rate ramp (R): leave it off to measure them."
#: the hint in an accelerometer's words
DETREND_HINT_ACCELEROMETER = DETREND_HINT.replace("rate random walk", "acceleration random walk").replace(
    "rate ramp", "acceleration ramp"
)
#: the rate unit an angle unit becomes when the file is said to hold rates
RATE_UNIT_OF_ANGLE = {"deg": "deg/s", "rad": "rad/s"}
FORMAT_HINT = (
    "How the file's columns are read (a change reads the file again): rate as is; angle integrated "
    "(differenced to rate); delta-angle per-sample increments (times the sample rate)"
)
#: segment choices: (label, AnalysisSettings.segment)
SEGMENT_CHOICES = (("every sample", "all"), ("static stretches only", "static"))
#: the sensor-kind choices: (label, AllanSettings.kind)
KIND_CHOICES = (("gyros", "gyro"), ("accelerometers", ACCELEROMETER.name))
KIND_HINT = (
    "Which sensors the Allan deviation and the noise terms are of: the gyros, or the accelerometer\n"
    "axes (acc* columns, in m/s² inside; terms in IEEE Std 1293 names: velocity random walk,\n"
    "bias instability in mg, ...). The Fusion tab always takes the gyros' terms."
)
SEGMENT_HINT = (
    "Static stretches only: the motion found (shaded grey on the drift plot) is left out as gaps, and\n"
    "each static stretch has its own mean removed (the noise terms are of the sensor at rest)"
)


class AllanControls(QWidget):
    """Widgets that set the analysis; ``request_changed`` when it must run again, ``units_changed``
    (the display unit), ``file_format_changed(units, data_type)`` when the user says the file holds
    something else (``units`` one of RATE_UNITS for rate, ANGLE_UNITS otherwise), ``kind_changed``
    (the sensor kind analysed, after the units)."""

    request_changed = Signal()
    units_changed = Signal(str)
    file_format_changed = Signal(str, str)
    kind_changed = Signal(str)

    def __init__(self, parent: QWidget | None = None, state: AllanState | None = None) -> None:
        super().__init__(parent)
        self.state = state if state is not None else AllanState()
        self._t_span: tuple[float, float] | None = None
        self._drift_data: tuple[np.ndarray, np.ndarray] | None = None
        self._recording = None
        self._colors: list = []
        self._shown = self.state.settings
        self._build_kind()
        self._build_data_group()
        self._build_allan_group()
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.data_group)
        layout.addWidget(self.allan_group)
        self._show(self._shown)
        self.state.settings_changed.connect(self._settings_changed)

    def _build_kind(self) -> None:
        self.kind = QComboBox()
        for label, key in KIND_CHOICES:
            self.kind.addItem(label, key)
        self.kind.setToolTip(KIND_HINT)
        self.kind.currentIndexChanged.connect(lambda _i: self.state.set_kind(self.kind.currentData()))
        self.kind_label = QLabel("Sensors:")
        self.kind_row = QWidget()  # placed by the tab, beside its channel boxes
        row = QHBoxLayout(self.kind_row)
        row.setContentsMargins(0, 0, 0, 0)
        row.addWidget(self.kind_label)
        row.addWidget(self.kind)
        self.kind_row.setVisible(False)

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
        self.drift_temperature = DriftTemperature(self.drift)  # a temperature channel, right axis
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
        self.rate.editingFinished.connect(lambda: self.state.set(rate_hz=self.rate.value()))
        self.data_group = QGroupBox("Data")
        box = QVBoxLayout(self.data_group)
        hint = QLabel("Drift (block means). Drag the blue range to analyse part of the record.")
        hint.setWordWrap(True)
        hint.setStyleSheet("color: #666666; font-size: 11px;")
        box.addWidget(hint)
        box.addWidget(self.drift)
        self.spike_marks = SpikeMarks(self.drift)
        self.motion_shading = MotionShading(self.drift)
        self.marker_lines = MarkerLines(self.drift)
        self.motion_label = QLabel("")
        self.motion_label.setWordWrap(True)
        self.motion_label.setStyleSheet("color: #b35c00; font-size: 11px;")
        self.motion_label.hide()
        self.markers = QComboBox()
        self.markers.setToolTip("Analyse the stretch between two of the operator's markers (dashed lines)")
        self.markers.activated.connect(self._marker_range_chosen)
        self.markers_row = QHBoxLayout()
        self.markers_row.addWidget(QLabel("Between markers"))
        self.markers_row.addWidget(self.markers, 1)
        self.despike = QCheckBox("Remove spikes")
        self.despike.setToolTip("Treat the spikes found (red marks) as missing samples of their gyro")
        self.despike.toggled.connect(lambda on: self.state.set(despike=on))
        self.segment = QComboBox()
        for label, key in SEGMENT_CHOICES:
            self.segment.addItem(label, key)
        self.segment.setToolTip(SEGMENT_HINT)
        self.segment.currentIndexChanged.connect(
            lambda _i: self.state.set(segment=self.segment.currentData())
        )
        box.addWidget(self.motion_label)
        box.addLayout(row)
        box.addLayout(self.markers_row)
        box.addWidget(self.despike)  # its own row: beside the range it pushed "Whole record" out of view
        self.temp_compensate = QCheckBox("Temperature compensation")
        self.temp_compensate.setEnabled(False)  # until a recording with a temperature channel opens
        self.temp_compensate.setToolTip(COMPENSATION_HINT)
        self.temp_compensate.toggled.connect(lambda on: self.state.set(temp_compensate=on))
        box.addWidget(self.temp_compensate)
        form = QFormLayout()
        form.addRow("Analyse", self.segment)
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
        self.per_decade.editingFinished.connect(lambda: self.state.set(taus=self._taus_chosen()))
        grid_row = QHBoxLayout()
        grid_row.addWidget(self.grid, 1)
        grid_row.addWidget(self.per_decade)
        self.units = QComboBox()
        self.units.addItems(list(KIND_UNITS[self.state.settings.kind]))
        self.units.currentTextChanged.connect(lambda unit: unit and self.state.set(units=unit))
        self.units.setToolTip("Unit of the σ axis and of the plot's read-out (the coefficients keep theirs)")
        self.allan_group = QGroupBox("Allan deviation")
        form = QFormLayout(self.allan_group)
        form.addRow("Detrend", detrend_row)
        form.addRow(self.detrend_note)
        form.addRow("Tau grid", grid_row)
        form.addRow("Plot units", self.units)

    # ------------------------------------------------------------ public API
    def request(self) -> AnalysisRequest:
        """The analysis the state's settings ask for."""
        return self.state.settings.request()

    @property
    def unit(self) -> str:
        return self.state.settings.units

    def sample_range(self) -> tuple[float, float]:
        """The range shown [s] (the whole record's span when the settings analyse all of it)."""
        lo, hi = self.range_region.getRegion()
        return float(lo), float(hi)

    def set_recording(self, recording, colors: list) -> None:
        """Draw ``recording``'s drift (of the kind analysed; ``colors`` one per gyro, the
        accelerometers take theirs in order), its markers and what it was read as; the range shown is
        the state's (the workspace resets it for a new recording, a grown one keeps it)."""
        self._recording, self._colors = recording, list(colors)
        self.kind_row.setVisible(bool(self.state.accelerometers))
        self.kind.setToolTip(
            f"{KIND_HINT}\nThis recording: {recording.n_gyros} gyros, accelerometers "
            f"{', '.join(self.state.accelerometers) or 'none'}"
        )
        t0, t1 = float(recording.t[0]), float(recording.t[-1])
        self._t_span = (t0, t1)
        self.range_region.blockSignals(True)
        self.range_region.setBounds((t0, t1))
        self.range_region.blockSignals(False)
        self._show_range(self.state.settings.sample_range)
        self._draw_drift()
        self.show_markers(t0, t1)
        self.show_file_format(recording.units, recording.data_type, recording.path is not None)
        channel = temperature_channel(recording)  # the compensation needs a temperature channel
        self.temp_compensate.setEnabled(channel is not None)
        self.temp_compensate.setToolTip(
            COMPENSATION_HINT if channel is not None else "The recording has no temperature channel (temp...)"
        )

    def _draw_drift(self) -> None:
        """Block means of the kind's channels (the gyros, or the accelerometer axes) in the unit."""
        recording = self._recording
        accelerometers = [n for n in self.state.accelerometers if n in recording.aux]  # of this one
        if self.state.settings.kind == ACCELEROMETER.name and accelerometers:
            data = np.column_stack([np.asarray(recording.aux[n], float) for n in accelerometers])
            data = data - np.nanmean(data, axis=0)  # gravity (1 g on one axis) would hide the rest
            t, means = drift_preview(recording.t, data)
        else:
            t, means = gyro_drift(recording)  # found by the reading worker for a file
        for item in self._drift_curves:
            self.drift.removeItem(item)
        colors = self._colors or ["#1f77b4"]
        self._drift_curves = [
            self.drift.plot(
                t, means[:, i] * DISPLAY_SCALE[self.unit], pen=pg.mkPen(colors[i % len(colors)], width=1)
            )
            for i in range(means.shape[1])
        ]
        self._drift_data = (t, means)
        self.drift.setLabel("left", self._drift_label(self.unit))
        self.drift_temperature.show(recording, drift_preview)

    def _drift_label(self, unit: str) -> str:
        what = "acc − mean" if self.state.settings.kind == ACCELEROMETER.name else "rate"
        return f"{what} [{pretty_unit(unit)}]"

    def show_markers(self, t0: float, t1: float) -> None:
        """Draw the state's markers and offer the stretches between them (hidden when there are none)."""
        markers = self.state.markers
        self.marker_lines.show(markers)
        self.markers.clear()
        for label, lo, hi in marker_ranges(markers, t0, t1) if markers else ():
            self.markers.addItem(f"{label} ({lo:.6g} to {hi:.6g} s)", (lo, hi))
        for i in range(self.markers_row.count()):
            self.markers_row.itemAt(i).widget().setVisible(bool(markers))

    def show_motion(self, quality) -> None:
        """Shade the motion stretches of an analysis' ``DataQuality`` and say so (None: clear)."""
        stretches = [] if quality is None else quality.motion_list
        self.motion_shading.show(stretches)
        note = motion_note(stretches, self.state.settings.segment)
        self.motion_label.setText(note)
        self.motion_label.setVisible(bool(note))

    def show_spikes(self, quality) -> None:
        """Mark the spikes of an analysis' ``DataQuality`` on the drift plot (None: clear)."""
        self.spike_marks.set_scale(DISPLAY_SCALE[self.unit])
        self.spike_marks.show(quality, self._drift_data)

    def clear_marks(self) -> None:
        """Nothing of a previous recording's analysis stays on the drift plot."""
        self.show_spikes(None)
        self.show_motion(None)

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
        self.state.set(detrend_order=order)

    def set_grid(self, grid: str, per_decade: int = 10) -> None:
        """``grid`` "octave", "decade" or "log" (with ``per_decade`` points)."""
        self.state.set(taus=f"log:{per_decade}" if grid == "log" else grid)

    def set_sample_range(self, t_start: float, t_stop: float) -> None:
        """Analyse ``t_start``..``t_stop`` [s] only (as if the range had been dragged there)."""
        self.range_region.setRegion((t_start, t_stop))

    def use_whole_record(self) -> None:
        self.state.set(sample_range=None)

    def session_state(self) -> dict:
        """The settings in session form (``AllanSettings.to_session``)."""
        return self.state.settings.to_session()

    # ------------------------------------------------------------- internals
    def _settings_changed(self, settings: AllanSettings) -> None:
        old, self._shown = self._shown, settings
        if settings.kind != old.kind and self._recording is not None:
            self._draw_drift()
        self._show(settings)
        if settings.units != old.units:
            self._units_changed(settings.units)
        if settings.kind != old.kind:
            self.kind_changed.emit(settings.kind)
        if settings.request() != old.request():
            self.request_changed.emit()

    def _show(self, s: AllanSettings) -> None:
        """Show ``s`` in the widgets (without writing it back)."""
        grid, _, per_decade = s.taus.partition(":")
        widgets = (
            self.detrend,
            self.grid,
            self.per_decade,
            self.rate,
            self.units,
            self.despike,
            self.segment,
            self.kind,
            self.temp_compensate,
        )
        for w in widgets:
            w.blockSignals(True)
        self.kind.setCurrentIndex(max(0, self.kind.findData(s.kind)))
        if [self.units.itemText(i) for i in range(self.units.count())] != list(KIND_UNITS[s.kind]):
            self.units.clear()
            self.units.addItems(list(KIND_UNITS[s.kind]))
        if s.detrend_order in DETREND_CHOICES:
            self.detrend.setCurrentIndex(DETREND_CHOICES.index(s.detrend_order))
        if self.grid.findData(grid) >= 0:
            self.grid.setCurrentIndex(self.grid.findData(grid))
        if per_decade.isdigit():
            self.per_decade.setValue(int(per_decade))
        self.per_decade.setEnabled(grid == "log")
        self.rate.setValue(s.rate_hz)
        if self.units.findText(s.units) >= 0:
            self.units.setCurrentText(s.units)
        self.despike.setChecked(s.despike)
        self.segment.setCurrentIndex(max(0, self.segment.findData(s.segment)))
        self.temp_compensate.setChecked(s.temp_compensate)
        for w in widgets:
            w.blockSignals(False)
        on = s.detrend_order is not None
        self.detrend_note.setText(
            DETREND_HINT_ACCELEROMETER if s.kind == ACCELEROMETER.name else DETREND_HINT
        )
        self.detrend_note.setStyleSheet(f"color: {'#b35c00' if on else '#666666'}; font-size: 11px;")
        self._show_range(s.sample_range)

    def _show_range(self, span: tuple[float, float] | None) -> None:
        whole = self._t_span if span is None else span
        if whole is not None:
            self.range_region.blockSignals(True)
            self.range_region.setRegion(whole)
            self.range_region.blockSignals(False)
        lo, hi = self.sample_range()
        which = "whole record" if span is None else "selected"
        self.range_label.setText(
            f"{which}: t = {lo:.6g} to {hi:.6g} s ({hi - lo:.6g} s)" if self._t_span else "no recording"
        )
        # "Between markers" names the stretch analysed, or none (blank) for any other range
        stretches = [self.markers.itemData(i) for i in range(self.markers.count())]
        self.markers.setCurrentIndex(stretches.index(span) if span in stretches else -1)

    def _range_moved(self) -> None:
        lo, hi = self.marker_lines.snap(self.sample_range())  # an edge dropped on a marker is on it
        if (lo, hi) != self.sample_range():
            self.range_region.blockSignals(True)
            self.range_region.setRegion((lo, hi))
            self.range_region.blockSignals(False)
        span = self._t_span or (lo, hi)
        self.state.set(sample_range=None if lo <= span[0] and hi >= span[1] else (lo, hi))

    def _marker_range_chosen(self, index: int) -> None:
        lo, hi = self.markers.itemData(index)
        self.state.set(sample_range=(lo, hi))

    def _taus_chosen(self) -> str:
        grid = self.grid.currentData()
        return f"log:{self.per_decade.value()}" if grid == "log" else grid

    def _detrend_changed(self) -> None:
        self.state.set(detrend_order=self.detrend.currentData())

    def _grid_changed(self) -> None:
        self.state.set(taus=self._taus_chosen())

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
        """Redraw the drift in ``unit`` and say so (the state's units changed)."""
        if self._drift_curves:
            t, means = self._drift_data
            for i, item in enumerate(self._drift_curves):
                item.setData(t, means[:, i] * DISPLAY_SCALE[unit])
            self.drift.setLabel("left", self._drift_label(unit))
        self.spike_marks.set_scale(DISPLAY_SCALE[unit])
        self.units_changed.emit(unit)
