"""The Fusion tab's parameter panel: noise terms, correlation, omega's driving noise, ARMA, samples.

The panel holds no analysis of its own: it shows the values it is given (noise terms from the Allan tab
or the core's estimate, the correlation the core computes), lets the user edit them, and returns the
choice as a :class:`FusionSettings`. Edited values are marked "edited" in the terms' sources. The two
editable tables (terms and correlation) are :mod:`~vgyro_gui.gui.fusion.tables`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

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

from vgyro_gui.core.fusion.pipeline import MIN_SAMPLES, FusionOptions, GyroTermsUsed, resolve_terms
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.gui.fusion.bandwidth_field import BandwidthField
from vgyro_gui.gui.fusion.tables import CorrelationBox, TermsBox
from vgyro_gui.gui.widgets.table_copy import install_copy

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


@dataclass(frozen=True)
class FusionSettings:
    """The panel's choice. ``samples`` is what was asked (None: all); ``correlation`` is the edited
    matrix, or ``None`` when the computed one stands."""

    options: FusionOptions
    samples: int | None
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray | None


def _index_of(combo: QComboBox, value: object) -> int:
    """The index of the item whose data is ``value`` (None included), -1 when there is none."""
    return next((i for i in range(combo.count()) if combo.itemData(i) == value), -1)


class FusionParamsPanel(QWidget):
    """Editable fusion parameters; ``changed`` fires on every user edit."""

    changed = Signal()
    recompute_correlation = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._names: tuple[str, ...] = ()
        self._available = 0
        self._filling = False
        self.terms_box = TermsBox()
        self.terms_box.edited.connect(self.changed)
        self.terms_table = self.terms_box.table
        self.terms_source = self.terms_box.source
        self.rho_box = CorrelationBox()
        self.rho_box.edited.connect(self.changed)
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
    def set_recording_shape(self, names: Sequence[str], available: int) -> None:
        """A new recording: its gyro names and the samples it has (for clipping the sample count)."""
        self._names, self._available = tuple(names), int(available)
        self._sync_samples()

    def set_terms(self, terms: Sequence[NoiseTerms], source: str) -> None:
        """Show the terms (resolved as the core does: value, else the 2-sigma bound) and their source."""
        self.terms_box.set_terms(resolve_terms(self._names, terms), source)

    def set_correlation(self, rho: np.ndarray) -> None:
        """Show the computed correlation (this discards edits)."""
        self.rho_box.set_correlation(rho, self._names)

    def set_omega_hint(self, omega_std: float) -> None:
        """Show the default omega step in use (after a run) as the field's placeholder."""
        self.omega_edit.setPlaceholderText(f"{omega_std:.4g}")
        if not self.omega_edit.text():
            self.omega_edit.setText(f"{omega_std:.4g}")

    # --------------------------------------------------------------- output
    def has_terms(self) -> bool:
        """Whether noise terms are shown (a run needs them)."""
        return self.terms_box.has_terms()

    def correlation_edited(self) -> bool:
        """Whether the shown correlation differs from the computed one."""
        return self.rho_box.edited_correlation() is not None

    def samples_to_use(self) -> tuple[int, bool]:
        """The samples the run will fuse and whether the request was clipped to what the recording has."""
        asked = self.samples_asked()
        if asked is None:
            return self._available, False
        return min(asked, self._available), asked > self._available

    def samples_asked(self) -> int | None:
        """The sample count asked for (a preset or the custom value), ``None`` for all samples."""
        preset = self.samples_preset.currentData()
        return self.samples_custom.value() if preset == 0 else preset

    def settings(self) -> FusionSettings:
        """The current choice (raises ValueError on an unreadable edited number)."""
        bandwidth = self.bandwidth.value()
        tuned = bandwidth is not None or self.omega_default.isChecked()  # the omega field is not read
        omega = None if tuned else float(self.omega_edit.text().replace(",", "."))
        options = FusionOptions(
            bandwidth_hz=bandwidth,
            detrend_order=self.detrend.currentData(),
            arma_order=(self.arma_p.value(), self.arma_q.value()),
            arma_method=self.arma_method.currentData(),
            arma_selection=self.arma_mode.currentData(),
            omega_std=omega,
            warmup_fraction=self.warmup.value() / 100.0,
            dynamic=self.dynamic.isChecked(),
            quantization_in_r=self.quantization.isChecked(),
        )
        return FusionSettings(
            options, self.samples_asked(), self.terms_box.edited_terms(), self.rho_box.edited_correlation()
        )

    # -------------------------------------------------------------- session
    def session_state(self) -> dict:
        """The parameters as edited, JSON-ready: terms as the run would use them, the edited correlation
        (``None`` when the computed one stands), omega step [deg/s] (``None``: default), ARMA, samples
        asked, warm-up [%], detrend, bandwidth [Hz] (``None``: the omega step rules). Raises ValueError
        on an unreadable edited number, as :meth:`settings`."""
        s = self.settings()
        o = s.options
        return {
            "terms": [asdict(t) for t in s.terms],  # name, N_deg_rh, K_deg_h15, Q_deg, sources
            "correlation": None if s.correlation is None else s.correlation.tolist(),
            "omega_std": o.omega_std,
            "arma_selection": o.arma_selection,
            "arma_p": o.arma_order[0],
            "arma_q": o.arma_order[1],
            "arma_method": o.arma_method,
            "samples": s.samples,
            "warmup_percent": self.warmup.value(),
            "detrend_order": o.detrend_order,
            "quantization_in_r": o.quantization_in_r,
            "dynamic": o.dynamic,
            "bandwidth_hz": o.bandwidth_hz,
        }

    def restore_session(self, state: dict) -> None:
        """Set the filter and data widgets from :meth:`session_state` (no ``changed``); the terms and the
        correlation go in with :meth:`apply_term_edits` and :meth:`apply_correlation` once they are shown."""
        self._filling = True
        self.omega_default.setChecked(state["omega_std"] is None)
        if state["omega_std"] is not None:
            self.omega_edit.setText(f"{state['omega_std']:.12g}")
        for combo, value in (
            (self.arma_mode, state["arma_selection"]),
            (self.arma_method, state["arma_method"]),
            (self.detrend, state["detrend_order"]),
        ):
            if _index_of(combo, value) >= 0:
                combo.setCurrentIndex(_index_of(combo, value))
        self.arma_p.setValue(state["arma_p"])
        self.arma_q.setValue(state["arma_q"])
        self.quantization.setChecked(state["quantization_in_r"])
        samples = state["samples"]
        preset = _index_of(self.samples_preset, samples) if samples != 0 else -1
        if preset < 0:
            self.samples_custom.setValue(samples)
            preset = _index_of(self.samples_preset, 0)
        self.samples_preset.setCurrentIndex(preset)
        self.warmup.setValue(state["warmup_percent"])
        self.dynamic.setChecked(state["dynamic"])
        self.bandwidth.set_value(state.get("bandwidth_hz"))  # absent in older sessions
        self._filling = False

    def apply_term_edits(self, terms: Sequence[dict]) -> None:
        """Type into the terms table the values :meth:`session_state` marked "edited" (gyros by name)."""
        self.terms_box.apply_edits(terms)

    def apply_correlation(self, rho: Sequence[Sequence[float]]) -> None:
        """Type an edited correlation into the table (ignored unless it has the table's shape)."""
        self.rho_box.apply(rho)

    # ------------------------------------------------------------- internals
    def _user_changed(self, *_: object) -> None:
        if not self._filling:
            self.changed.emit()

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
