"""The Fusion tab's parameter panel: noise terms, correlation, omega's driving noise, ARMA, samples.

The panel is a view of the workspace's :class:`~vgyro_gui.workspace.fusion_state.FusionState`, bound
both ways: each setting of :data:`~vgyro_gui.workspace.fusion_state.SETTINGS` has one entry in the
panel's binding table (``_bindings``: how its widgets read and show it); a user's change writes the
settings into the state, and a change of the state (a session restored) shows in the widgets. Edited
terms are marked "edited" in their sources. The two editable tables (terms and correlation) are
:mod:`~vgyro_gui.gui.fusion.tables`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from PySide6.QtCore import Signal
from PySide6.QtGui import QDoubleValidator, QFont
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.fusion.pipeline import MIN_SAMPLES, resolve_terms
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.core.thermal import COMPENSATION_HINT
from vgyro_gui.gui.fusion.bandwidth_field import BandwidthField
from vgyro_gui.gui.fusion.tables import CorrelationBox, TermsBox
from vgyro_gui.gui.widgets.table_copy import install_copy
from vgyro_gui.workspace.fusion_state import SETTINGS, FusionSettings, FusionState

#: the sample-count presets: label -> samples (None: all the recording has, 0: custom)
SAMPLE_PRESETS: dict[str, int | None] = {
    "All samples": None,
    "6,000 (paper Fig. 7)": 6_000,
    "60,000 (paper Fig. 8)": 60_000,
    "90,000 (paper Fig. 9)": 90_000,
    "Custom": 0,
}
ARMA_MODES = {"Fixed order": "fixed", "Automatic, by AIC": "aic", "Automatic, by BIC": "bic"}
ARMA_METHODS = {"Two-stage least squares (paper)": "ls", "Maximum likelihood (statsmodels)": "mle"}
DETREND_CHOICES = {"Cubic (paper)": 3, "None": None, "Mean only": 0, "Linear": 1, "Quadratic": 2}
SEGMENT_CHOICES = {"Every sample": "all", "Static stretches only": "static"}
BOUND_CHOICES = {"Use the 2σ bound": "use", "Leave the term out": "leave out"}


def _index_of(combo: QComboBox, value: object) -> int:
    """The index of the item whose data is ``value`` (None included), -1 when there is none."""
    return next((i for i in range(combo.count()) if combo.itemData(i) == value), -1)


def _combo_binding(combo: QComboBox) -> tuple[Callable[[], Any], Callable[[Any], None]]:
    """Read and show a setting that is a combo's item data (a value it lacks leaves it as it is)."""

    def show(value: Any) -> None:
        if _index_of(combo, value) >= 0:
            combo.setCurrentIndex(_index_of(combo, value))

    return combo.currentData, show


class FusionParamsPanel(QWidget):
    """Editable fusion parameters, a view of ``state``; ``invalid(str)`` says why an edit was refused."""

    invalid = Signal(str)
    recompute_correlation = Signal()

    def __init__(self, state: FusionState | None = None, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.state = state if state is not None else FusionState()
        self._names: tuple[str, ...] = ()
        self._available = 0
        self._filling = False
        self.terms_box = TermsBox(self.state)
        self.terms_box.invalid.connect(self.invalid)
        self.terms_table = self.terms_box.table
        self.terms_source = self.terms_box.source
        self.rho_box = CorrelationBox(self.state)
        self.rho_box.invalid.connect(self.invalid)
        self.rho_box.recompute.connect(self.recompute_correlation)
        self.rho_table = self.rho_box.table
        for table in (self.terms_table, self.rho_table):
            install_copy(table)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.terms_box)
        layout.addWidget(self.rho_box)
        layout.addWidget(self._build_filter_box())
        layout.addWidget(self._build_data_box())
        layout.addStretch(1)
        self._bindings = self._bind()
        self._show_settings(self.state.settings)
        self.state.settings_changed.connect(self._show_settings)

    def _bind(self) -> dict[str, tuple[Callable[[], Any], Callable[[Any], None]]]:
        """Each setting's (read from the widgets, show in the widgets): the one binding table."""
        bindings = {
            "omega_std": (self._read_omega, self._show_omega),
            "arma_selection": _combo_binding(self.arma_mode),
            "arma_p": (self.arma_p.value, self.arma_p.setValue),
            "arma_q": (self.arma_q.value, self.arma_q.setValue),
            "arma_method": _combo_binding(self.arma_method),
            "samples": (self.samples_asked, self._show_samples),
            "warmup_percent": (self.warmup.value, self.warmup.setValue),
            "detrend_order": _combo_binding(self.detrend),
            "quantization_in_r": (self.quantization.isChecked, self.quantization.setChecked),
            "dynamic": (self.dynamic.isChecked, self.dynamic.setChecked),
            "bandwidth_hz": (self.bandwidth.value, self.bandwidth.set_value),
            "segment": _combo_binding(self.segment),
            "bounds": _combo_binding(self.bounds),
            "temp_compensate": (self.temp_compensate.isChecked, self.temp_compensate.setChecked),
        }
        assert tuple(bindings) == SETTINGS, "every fusion setting has one binding"
        return bindings

    # ------------------------------------------------------------ building
    def _build_filter_box(self) -> QGroupBox:
        box = QGroupBox("Filters")
        form = QFormLayout(box)
        self.omega_default = QCheckBox("default")
        self.omega_default.setToolTip(
            "Default: the quietest gyro's rate random walk over one sample step\n"
            "(K_min √T, K the rate random walk and T the sample period: the paper's choice)"
        )
        self.omega_default.setChecked(True)
        self.omega_edit = QLineEdit()
        self.omega_edit.setValidator(QDoubleValidator(1e-15, 1e3, 6, self))
        self.omega_edit.setEnabled(False)
        self.omega_edit.setToolTip(
            "Per-step standard deviation of omega's random walk, deg/s (the paper's σ'). It sets how\n"
            "much the filters smooth: smaller is smoother on static data and slower on motion."
        )
        self.omega_default.toggled.connect(lambda on: self.omega_edit.setEnabled(not on))
        omega_row = QHBoxLayout()
        omega_row.addWidget(self.omega_edit, 1)
        omega_row.addWidget(self.omega_default)
        form.addRow("ω step σ' (deg/s)", omega_row)
        self.bandwidth = BandwidthField(self.omega_default, self.omega_edit, self._user_changed)
        form.addRow("Bandwidth (Hz)", self.bandwidth)
        self.arma_mode = self._combo(ARMA_MODES)
        self.arma_p, self.arma_q = QSpinBox(), QSpinBox()
        for spin, value, top in ((self.arma_p, 2, 4), (self.arma_q, 1, 3)):
            spin.setRange(0, top)
            spin.setValue(value)
            spin.valueChanged.connect(self._user_changed)
        self.arma_mode.currentIndexChanged.connect(self._sync_arma_enabled)
        order = QHBoxLayout()
        order.addWidget(QLabel("p"))
        order.addWidget(self.arma_p)
        order.addWidget(QLabel("q"))
        order.addWidget(self.arma_q)
        order.addStretch(1)
        self.arma_mode.setToolTip(
            "Order of the ARMA model of VG1's output that VG2 uses: fixed (p, q below; the paper's\n"
            "ARMA(2, 1)), or chosen by the AIC or BIC information criterion"
        )
        self.arma_p.setToolTip("p: number of autoregressive coefficients (m1, m2, ...)")
        self.arma_q.setToolTip("q: number of moving-average coefficients (r1, ...)")
        form.addRow("ARMA order", self.arma_mode)
        form.addRow("", order)
        self.arma_method = self._combo(ARMA_METHODS)
        self.arma_method.setToolTip(
            "How the ARMA coefficients are estimated: two-stage least squares as in the paper,\n"
            "or exact maximum likelihood (slower; statsmodels)"
        )
        form.addRow("ARMA fit", self.arma_method)
        self.detrend = self._combo(DETREND_CHOICES)
        self.detrend.setToolTip(
            "Polynomial removed from each gyro before the correlation and the filters\n"
            "(the paper removes a cubic)"
        )
        form.addRow("Detrend", self.detrend)
        self.quantization = QCheckBox("with quantization 2Q²/T²")
        self.quantization.setChecked(True)
        self.quantization.setToolTip(
            "Add the quantization noise 2Q²/T² (Q the quantization coefficient, T the sample period)\n"
            "to each gyro's measurement noise R"
        )
        self.quantization.toggled.connect(self._user_changed)
        form.addRow("R", self.quantization)
        self.bounds = self._combo(BOUND_CHOICES)
        self.bounds.setToolTip(
            "A rate random walk K the Allan curve does not show (only its 2σ upper bound, shown\n"
            '"≤ … (2σ bound)" in the terms): use the bound (the core\'s choice: the filters then let the\n'
            "bias wander as fast as the bound allows), or leave the term out (K = 0 for that gyro)"
        )
        form.addRow("K bounds", self.bounds)
        for widget in (self.omega_default, self.omega_edit):
            (widget.toggled if widget is self.omega_default else widget.editingFinished).connect(
                self._user_changed
            )
        return box

    def _build_data_box(self) -> QGroupBox:
        box = QGroupBox("Data")
        form = QFormLayout(box)
        self.samples_preset = self._combo(SAMPLE_PRESETS)
        self.samples_custom = QSpinBox()
        self.samples_custom.setRange(MIN_SAMPLES, 100_000_000)
        self.samples_custom.setSingleStep(1_000)
        self.samples_custom.setValue(6_000)
        self.samples_custom.setGroupSeparatorShown(True)
        self.samples_custom.valueChanged.connect(self._user_changed)
        self.samples_preset.currentIndexChanged.connect(self._sync_samples)
        self.samples_preset.setToolTip(
            "How many samples from the start of the recording are fused; the presets are the paper's\n"
            "runs of 6,000, 60,000 and 90,000 samples at 100 Hz (1, 10 and 15 minutes; Figs. 7-9)"
        )
        self.samples_custom.setToolTip("Number of samples to fuse (with Samples set to Custom)")
        self.samples_note = QLabel("")
        self.samples_note.setWordWrap(True)
        note_font = QFont(self.samples_note.font())
        note_font.setItalic(True)
        self.samples_note.setFont(note_font)
        form.addRow("Samples", self.samples_preset)
        form.addRow("", self.samples_custom)
        form.addRow("", self.samples_note)
        self.segment = self._combo(SEGMENT_CHOICES)
        self.segment.setToolTip(
            "Static stretches only: the motion found in the recording is left out, each static stretch\n"
            "with its own mean removed, the stretches joined as gaps (vgyro fuse --segment static).\n"
            "A noise model fitted through turns is wrong."
        )
        form.addRow("Segment", self.segment)
        self.temp_compensate = QCheckBox("Temperature compensation")
        self.temp_compensate.setToolTip(COMPENSATION_HINT)
        self.temp_compensate.setEnabled(False)  # until a recording with a temperature channel opens
        self.temp_compensate.toggled.connect(self._user_changed)
        form.addRow("Thermal", self.temp_compensate)
        self.warmup = QSpinBox()
        self.warmup.setRange(0, 80)
        self.warmup.setValue(10)
        self.warmup.setSuffix(" % left out")
        self.warmup.setToolTip(
            "Share of the run left out at the start before the 1σ is taken: the filters' start-up\n"
            "transient, not noise"
        )
        self.warmup.valueChanged.connect(self._user_changed)
        form.addRow("Warm-up", self.warmup)
        self.dynamic = QCheckBox("turntable check")
        self.dynamic.setChecked(True)
        self.dynamic.setToolTip(
            "Also run the filters over a simulated turntable rate added to this noise, and report each\n"
            "output's RMS error against the true rate: a filter that smooths by lagging shows here"
        )
        self.dynamic.toggled.connect(self._user_changed)
        form.addRow("Dynamic", self.dynamic)
        self._sync_samples()
        self._sync_arma_enabled()
        return box

    def _combo(self, choices: Mapping[str, object]) -> QComboBox:
        combo = QComboBox()
        for label, value in choices.items():
            combo.addItem(label, value)
        combo.currentIndexChanged.connect(self._user_changed)
        return combo

    # ---------------------------------------------------------------- input
    def set_temperature_channel(self, channel: str | None) -> None:
        """The recording's temperature channel (None: none, and the compensation cannot be asked)."""
        self.temp_compensate.setEnabled(channel is not None)
        self.temp_compensate.setToolTip(
            COMPENSATION_HINT if channel is not None else "The recording has no temperature channel (temp...)"
        )

    def set_recording_shape(self, names: Sequence[str], available: int) -> None:
        """A new recording: its gyro names and the samples it has (for clipping the sample count)."""
        self._names, self._available = tuple(names), int(available)
        self.rho_box.set_correlation(None, self._names)
        self._sync_samples()

    def set_terms(self, terms: Sequence[NoiseTerms], source: str) -> None:
        """The recording's terms (resolved as the core does: value, else the 2-sigma bound) and their
        source, into the state (a session's edited ones over them)."""
        self.state.set_terms(resolve_terms(self._names, terms), source)

    def set_correlation(self, rho: np.ndarray | None) -> None:
        """Show the computed correlation (None: not computed yet)."""
        self.rho_box.set_correlation(rho, self._names)

    def set_omega_hint(self, omega_std: float) -> None:
        """Show the default omega step in use (after a run) as the field's placeholder."""
        self.omega_edit.setPlaceholderText(f"{omega_std:.4g}")
        if not self.omega_edit.text():
            self.omega_edit.setText(f"{omega_std:.4g}")

    # --------------------------------------------------------------- output
    def has_terms(self) -> bool:
        """Whether noise terms for the recording's gyros are known (a run needs them)."""
        return bool(self.state.terms) and tuple(t.name for t in self.state.terms) == self._names

    def samples_to_use(self) -> tuple[int, bool]:
        """The samples the run will fuse and whether the request was clipped to what the recording has."""
        asked = self.state.settings.samples
        if asked is None:
            return self._available, False
        return min(asked, self._available), asked > self._available

    def samples_asked(self) -> int | None:
        """The sample count the widgets ask for (a preset or the custom value), ``None`` for all."""
        preset = self.samples_preset.currentData()
        return self.samples_custom.value() if preset == 0 else preset

    # ------------------------------------------------------------- binding
    def _read_omega(self) -> float | None:
        text = self.omega_edit.text().strip().replace(",", ".")
        if self.omega_default.isChecked() or not text or self.bandwidth.text():
            return None  # the default, or tuned to the bandwidth (the field shows the tuned step)
        try:
            return float(text)
        except ValueError:  # the validator lets intermediate text through: the last value stands
            return self.state.settings.omega_std

    def _show_omega(self, omega: float | None) -> None:
        self.omega_default.setChecked(omega is None)
        if omega is not None:
            self.omega_edit.setText(f"{omega:.12g}")
        self.bandwidth.sync()

    def _show_samples(self, samples: int | None) -> None:
        preset = _index_of(self.samples_preset, samples) if samples != 0 else -1
        if preset < 0:
            self.samples_custom.setValue(int(samples or MIN_SAMPLES))
            preset = _index_of(self.samples_preset, 0)
        self.samples_preset.setCurrentIndex(preset)

    def _show_settings(self, settings: FusionSettings) -> None:
        """Show ``settings`` in the widgets (no write back)."""
        self._filling = True
        for name, (read, show) in self._bindings.items():
            value = getattr(settings, name)
            if read() != value:
                show(value)
        self._filling = False
        self._sync_samples()
        self._sync_arma_enabled()

    # ------------------------------------------------------------- internals
    def _user_changed(self, *_: object) -> None:
        if self._filling or not hasattr(self, "_bindings"):
            return
        try:
            values = {name: read() for name, (read, _) in self._bindings.items()}
        except ValueError as exc:  # a bandwidth being typed
            self.invalid.emit(f"Fusion parameters: {exc}")
            return
        self.state.set(**values)

    def _sync_arma_enabled(self) -> None:
        fixed = self.arma_mode.currentData() == "fixed"
        self.arma_p.setEnabled(fixed)
        self.arma_q.setEnabled(fixed)

    def _sync_samples(self) -> None:
        self.samples_custom.setVisible(self.samples_preset.currentData() == 0)
        used, clipped = self.samples_to_use()
        if not self._available:
            text = ""
        elif clipped:
            text = f"The recording has only {self._available:,} samples: all of them are used."
        else:
            text = f"{used:,} of {self._available:,} samples"
        self.samples_note.setText(text)
