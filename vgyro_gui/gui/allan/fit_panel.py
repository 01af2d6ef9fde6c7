"""The interactive slope-fitting panel of the Allan tab: draggable tau ranges, a joint-fit mode, a table.

Slope fits (the default mode): each IEEE Std 952 term has a ``pg.LinearRegionItem`` on the plot, in
its log10(tau) coordinates, first placed from ``suggest_segments``. A region belongs to the gyro
chosen in the panel (each gyro keeps its own ranges). The core's ``fit_range`` runs in a worker when
a drag finishes (and, throttled to one fit per :data:`PREVIEW_MS`, while dragging); the term's line
of fixed slope is drawn through the fit and the coefficient shown in the table.

Joint fit: the weighted five-term fit of the core, its model curve for every gyro (solid over the
taus fitted), the contribution of each term of the chosen gyro and every gyro's residuals; its tau
range can be set by hand, and "Simulate from these terms" overlays the Allan deviation of a recording
simulated from the coefficients shown (:mod:`.joint_controls`). A rejected model ("poor fit") is
flagged in the table and in a warning line under the panel, in both modes.

On accelerometers (:meth:`FitPanel.set_kind`) the same fits run on the axes' m/s^2; the boxes, the
channel chooser and the tooltips name the terms as IEEE Std 1293 does (velocity random walk, ...),
the table shows them in its units (:mod:`vgyro_gui.gui.widgets.coefficient_table`) and
:meth:`FitPanel.payload` stays in the analysis's units under the gyro's term names.
"""

from __future__ import annotations

import math

import pyqtgraph as pg
from PySide6.QtCore import QTimer, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QButtonGroup,
    QCheckBox,
    QComboBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QRadioButton,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.channel_kinds import GYRO, ChannelKind
from vgyro_gui.core.flags import gyro_flags
from vgyro_gui.core.noise.fit import RangeFit, fit_joint
from vgyro_gui.core.noise.seeding import seeded_ranges
from vgyro_gui.core.noise.segments import TauRange
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.core.simulation.from_terms import simulated_allan
from vgyro_gui.gui.allan.fit_overlays import (
    draw_joint,
    draw_range_lines,
    draw_simulated,
    range_note,
    share_warning,
    slope_warning,
)
from vgyro_gui.gui.allan.fit_ranges import fit_jobs
from vgyro_gui.gui.allan.joint_controls import JointControls
from vgyro_gui.gui.allan.term_help import few_points_warning, term_tooltip
from vgyro_gui.gui.widgets.allan_plot import AllanPlot
from vgyro_gui.gui.widgets.coefficient_table import CoefficientTable
from vgyro_gui.gui.widgets.table_copy import install_copy
from vgyro_gui.gui.workers import TaskRunner

#: region colour of each term
TERM_COLORS = {
    "quantization": "#8c564b",
    "angle_random_walk": "#17becf",
    "bias_instability": "#bcbd22",
    "rate_random_walk": "#ff7f0e",
    "rate_ramp": "#e377c2",
}
#: at most one preview fit per this many milliseconds while a region is dragged
PREVIEW_MS = 100
MODES = ("range", "joint")


class FitPanel(QWidget):
    """Slope-fit regions, joint-fit mode and the coefficient table (:attr:`table`, placed by the tab).

    Signals
    -------
    coefficients_changed(payload) : after a fit finished, a mode switch or a new analysis; the payload
        is :meth:`payload`, a tuple of ``(gyro name, NoiseTerms)``.
    """

    coefficients_changed = Signal(object)

    def __init__(self, plot: AllanPlot, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.plot = plot
        self.table = CoefficientTable()
        install_copy(self.table)
        self._analysis = None
        self._ranges: dict[str, dict[str, TauRange]] = {}
        self._fits: dict[tuple[str, str], RangeFit | str] = {}
        self._edited = False
        self._mode = "range"
        self._restored: dict | None = None
        self._fitter = TaskRunner(self)
        self._fitter.finished.connect(self._fits_arrived)
        self._fitter.failed.connect(lambda message: self.table.setToolTip(message))
        self._joints: dict = {}  # gyro -> JointFit over the range set by hand
        self._joint_range: tuple[float, float] | None = None
        self._simulated: list | None = None
        self._checker = TaskRunner(self)  # joint refits and simulations
        self._checker.finished.connect(self._check_arrived)
        self._checker.failed.connect(lambda message: self.joint_controls.set_warnings([message]))
        self._preview = QTimer(self, singleShot=True, interval=PREVIEW_MS)
        self._preview.timeout.connect(lambda: self._submit(final=False))
        self._kind = GYRO
        self._build()

    def _build(self) -> None:
        self.range_button = QRadioButton("Slope fits")
        self.joint_button = QRadioButton("Joint fit")
        self.range_button.setToolTip(
            "A line of each term's slope fitted over the tau range you drag on the plot"
        )
        self.joint_button.setToolTip(
            "All five terms fitted together, weighted by the correlated uncertainties"
        )
        self.range_button.setChecked(True)
        group = QButtonGroup(self)
        group.addButton(self.range_button)
        group.addButton(self.joint_button)
        self.joint_button.toggled.connect(lambda on: self.set_mode("joint" if on else "range"))
        modes = QHBoxLayout()
        modes.addWidget(self.range_button)
        modes.addWidget(self.joint_button)
        self.gyro_combo = QComboBox()
        self.gyro_combo.setToolTip("The gyro whose ranges, lines and residuals are drawn")
        self.gyro_combo.currentTextChanged.connect(self._gyro_changed)
        self.reset_button = QPushButton("Reset to suggestions")
        self.reset_button.setToolTip("Put every range back where the automatic segment detection placed it")
        self.reset_button.clicked.connect(self.reset_to_suggestions)
        form = QFormLayout()
        form.addRow("Mode", modes)
        self.channel_label = QLabel("Gyro")
        form.addRow(self.channel_label, self.gyro_combo)
        terms = QVBoxLayout()
        terms.setSpacing(2)
        self.checks: dict[str, QCheckBox] = {}
        self.regions: dict[str, pg.LinearRegionItem] = {}
        for name in TERMS:
            box = QCheckBox()
            box.setStyleSheet(
                f"QCheckBox {{ border-left: 6px solid {TERM_COLORS[name]}; padding-left: 4px; }}"
            )
            box.toggled.connect(lambda on, n=name: self._check_toggled(n, on))
            self.checks[name] = box
            terms.addWidget(box)
            self.regions[name] = self._make_region(name)
        self.set_kind(GYRO)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(form)
        layout.addLayout(terms)
        layout.addWidget(self.reset_button)
        self.joint_controls = JointControls()
        self.joint_controls.range_edited.connect(self.set_joint_range)
        self.joint_controls.simulate_requested.connect(self.simulate_from_terms)
        self.joint_controls.apply_all_requested.connect(self.apply_range_to_all)
        self.joint_controls.show_mode(self._mode)
        layout.addWidget(self.joint_controls)

    def _make_region(self, name: str) -> pg.LinearRegionItem:
        fill = QColor(TERM_COLORS[name])
        fill.setAlpha(30)
        hover = QColor(fill)
        hover.setAlpha(80)
        region = pg.LinearRegionItem(
            (0.0, 1.0), brush=fill, hoverBrush=hover, pen=pg.mkPen(TERM_COLORS[name], width=2)
        )
        region.setZValue(-10)
        position = 0.96 - 0.06 * TERMS.index(name)  # staggered: overlapping ranges keep readable labels
        pg.InfLineLabel(
            region.lines[0], TERM_INFO[name].symbol, position=position, anchors=[(0, 0), (0, 0)], color="k"
        )
        region.sigRegionChanged.connect(lambda r, n=name: self._dragged(n, final=False))
        region.sigRegionChangeFinished.connect(lambda r, n=name: self._dragged(n, final=True))
        region.hide()
        self.plot.plot.addItem(region)
        return region

    # ------------------------------------------------------------ public API
    @property
    def mode(self) -> str:
        """``"range"`` (slope fits over the regions) or ``"joint"`` (the joint weighted fit)."""
        return self._mode

    @property
    def kind(self) -> ChannelKind:
        """The sensors the analysis shown is of (``core.channel_kinds.GYRO`` or ``ACCELEROMETER``)."""
        return self._kind

    def set_kind(self, kind: ChannelKind) -> None:
        """Name the terms, their tooltips and the channel chooser as ``kind`` does."""
        self._kind = kind
        gyro = kind is GYRO
        self.channel_label.setText("Gyro" if gyro else "Axis")
        self.gyro_combo.setToolTip(
            f"The {'gyro' if gyro else 'accelerometer axis'} whose ranges, lines and residuals are drawn"
        )
        for col, name in enumerate(TERMS):
            info = TERM_INFO[name]
            self.checks[name].setText(
                f"{info.symbol}  {kind.term_name(name).replace('_', ' ')}  (slope {info.slope:+g})"
            )
            self.checks[name].setToolTip(term_tooltip(name, kind))
            self.table.horizontalHeaderItem(col).setToolTip(term_tooltip(name, kind))

    @property
    def active_gyro(self) -> str:
        return self.gyro_combo.currentText()

    @property
    def fitter(self) -> TaskRunner:
        """The worker running the range fits (tests wait on it)."""
        return self._fitter

    def set_analysis(self, analysis, kind: ChannelKind | None = None) -> None:
        """Show a new ``RecordingAnalysis`` (of ``kind``'s channels: by default the kind of the table's
        display unit); ranges the user moved are kept when the gyros are the same."""
        self.set_kind(kind if kind is not None else self.table.kind)
        names = [g.name for g in analysis.gyros]
        same = self._analysis is not None and names == [g.name for g in self._analysis.gyros]
        self._analysis = analysis
        self._fits = {}
        self._joints, self._simulated = {}, None
        draw_simulated(self.plot, None, None)
        restored, self._restored = self._restored, None
        if restored is not None:
            self._seed_from_suggestions()
            self._restore_ranges(restored["regions"])
        elif not (same and self._edited):
            self._seed_from_suggestions()
        else:
            self._fits.update(self._suggested_fits_matching())
        if [self.gyro_combo.itemText(i) for i in range(self.gyro_combo.count())] != names:
            self.gyro_combo.blockSignals(True)
            self.gyro_combo.clear()
            self.gyro_combo.addItems(names)
            self.gyro_combo.blockSignals(False)
            self.table.set_gyros(names)
        if restored is not None:
            self._restore_view(restored["mode"], restored["active_gyro"])
        self._place_regions()
        self._submit(final=True, gyros=names)
        if self._joint_range is not None:
            self.set_joint_range(self._joint_range)

    def clear(self) -> None:
        """A new recording: nothing of the previous one's analysis (fits, ranges, rows, lines) stays;
        a fit still running for it is dropped when it arrives (it names its analysis)."""
        self._preview.stop()
        self._analysis, self._fits, self._ranges, self._edited = None, {}, {}, False
        self._joints, self._simulated = {}, None
        self.gyro_combo.blockSignals(True)
        self.gyro_combo.clear()
        self.gyro_combo.blockSignals(False)
        self.table.set_gyros([])
        self._place_regions()

    def set_mode(self, mode: str) -> None:
        """Switch between ``"range"`` and ``"joint"``."""
        if mode not in MODES:
            raise ValueError(f"unknown fit mode {mode!r}: use {' or '.join(MODES)}")
        self._show_mode(mode)
        self._place_regions()
        self._refresh()
        self._emit()

    def set_active_gyro(self, name: str) -> None:
        self.gyro_combo.setCurrentText(name)

    def set_region(self, term: str, tau_min: float, tau_max: float) -> None:
        """Move ``term``'s range of the active gyro to ``tau_min``..``tau_max`` [s], as a finished drag."""
        self.checks[term].setChecked(True)
        self.regions[term].setRegion((math.log10(tau_min), math.log10(tau_max)))

    def reset_to_suggestions(self) -> None:
        """Every gyro's ranges back to the automatic suggestions."""
        if self._analysis is None:
            return
        self._fits = {}
        self._seed_from_suggestions()
        self._place_regions()
        self._submit(final=True, gyros=list(self._ranges))

    def session_state(self) -> dict:
        """Mode, gyro shown and every gyro's ranges [s] with their boxes, JSON-ready (for a session)."""
        return {
            "mode": self._mode,
            "active_gyro": self.active_gyro or None,
            "regions": {
                g: {
                    t: {"tau_min": r.tau_min, "tau_max": r.tau_max, "enabled": r.enabled}
                    for t, r in ranges.items()
                }
                for g, ranges in self._ranges.items()
            },
        }

    def restore_session(self, state: dict | None) -> None:
        """Use :meth:`session_state`'s mode, gyro and ranges for the next :meth:`set_analysis` (its
        gyros and terms that the state lacks start from the suggestions); ``None`` forgets a pending one."""
        self._restored = state

    @property
    def ranges(self) -> dict[str, dict[str, TauRange]]:
        """Every gyro's tau range per term (the panel's; the tab copies them into its state)."""
        return self._ranges

    def tau_range(self, term: str, gyro: str | None = None) -> TauRange | None:
        return self._ranges.get(gyro or self.active_gyro, {}).get(term)

    def payload(self) -> tuple[tuple[str, NoiseTerms], ...]:
        """The coefficients shown in the table: ``((gyro name, NoiseTerms), ...)``."""
        if self._analysis is None:
            return ()
        return tuple(
            (g.name, NoiseTerms(**{t: self._shown(g, t)[0] or self._empty(t) for t in TERMS}))
            for g in self._analysis.gyros
        )

    def fit_flags(self) -> dict[str, dict[str, tuple[str, ...]]]:
        """gyro -> term -> the export flags of each cell shown beside its coefficient's own
        (``core.flags``): its fit rejected (the joint fit's; a slope fit's whose rejection the joint
        fit does not explain, as its ⚠ says) and its gyro's stuck or clipped samples and motion."""
        if self._analysis is None:
            return {}
        quality = self._analysis.quality
        flags: dict[str, dict[str, tuple[str, ...]]] = {}
        for i, gyro in enumerate(self._analysis.gyros):
            joint = self.joint(gyro.name)
            per_term = {}
            for term in TERMS:
                if self._mode == "joint":
                    rejected = bool(joint.rejected)
                else:
                    fit = self._fits.get((gyro.name, term))
                    shown = isinstance(fit, RangeFit) and self._ranges[gyro.name][term].enabled
                    rejected = shown and slope_warning(fit, joint) is not None
                per_term[term] = gyro_flags(quality, i, rejected)
            flags[gyro.name] = per_term
        return flags

    @property
    def checker(self) -> TaskRunner:
        """The worker running joint refits and simulations (tests wait on it)."""
        return self._checker

    def joint(self, gyro: str):
        """The ``JointFit`` shown for ``gyro``: over the range set by hand, else the analysis' own."""
        return self._joints.get(gyro, self._gyro(gyro).joint)

    def set_joint_range(self, tau_range: tuple[float, float] | None) -> None:
        """Refit every gyro's joint model over ``tau_range`` [s] (None: back to the automatic range)."""
        self._joint_range = tau_range
        if self._analysis is None:
            return
        if tau_range is None:
            self._joints = {}
            self._refresh()
            self._emit()
            return
        analysis = self._analysis

        def job(progress):
            out = {}
            for k, g in enumerate(analysis.gyros):
                out[g.name] = fit_joint(g.octave if g.octave is not None else g.allan, tau_range=tau_range)
                progress((k + 1) / len(analysis.gyros))
            return analysis, "joints", out

        self._checker.submit(job)

    def simulate_from_terms(self) -> None:
        """Simulate a recording from the joint coefficients shown and overlay its Allan deviations."""
        if self._analysis is None:
            return
        analysis = self._analysis
        terms = [self.joint(g.name).terms for g in analysis.gyros]
        taus = analysis.settings.taus

        def job(progress):
            return (
                analysis,
                "simulated",
                simulated_allan(terms, analysis.samples, analysis.rate_hz, taus, 0, progress),
            )

        self._checker.submit(job)

    def apply_range_to_all(self) -> None:
        """Give every gyro the active gyro's ranges and ticked terms, and fit them."""
        if self._analysis is None:
            return
        source = dict(self._ranges[self.active_gyro])
        for name in self._ranges:
            self._ranges[name] = dict(source)
        self._edited = True
        self._submit(final=True, gyros=list(self._ranges))

    def shutdown(self) -> None:
        self._preview.stop()
        self._fitter.shutdown()
        self._checker.shutdown()

    # ------------------------------------------------------------- internals
    @staticmethod
    def _empty(term: str) -> Coefficient:
        return Coefficient(None, None, None, TERM_INFO[term].unit)

    def _gyro(self, name: str):
        return next(g for g in self._analysis.gyros if g.name == name)

    def _log_span(self, gyro: str) -> tuple[float, float]:
        tau = self._gyro(gyro).allan.tau
        return math.log10(tau[0]), math.log10(tau[-1])

    def _seed_from_suggestions(self) -> None:
        self._edited = False
        self._ranges = {}
        for g in self._analysis.gyros:
            ranges, fits = seeded_ranges(g)
            self._ranges[g.name] = ranges
            self._fits.update({(g.name, t): fit for t, fit in fits.items()})

    def _restore_ranges(self, regions: dict) -> None:
        for name, ranges in regions.items():
            for t, r in ranges.items():
                if name in self._ranges and t in TERMS:
                    self._ranges[name][t] = TauRange(t, r["tau_min"], r["tau_max"], r["enabled"])
        self._edited = True

    def _restore_view(self, mode: str, gyro: str | None) -> None:
        if mode in MODES:
            self._show_mode(mode)
        if gyro is not None and self.gyro_combo.findText(gyro) >= 0:
            self.gyro_combo.blockSignals(True)
            self.gyro_combo.setCurrentText(gyro)
            self.gyro_combo.blockSignals(False)

    def _show_mode(self, mode: str) -> None:
        self._mode = mode
        self.joint_controls.show_mode(mode)
        self.joint_button.blockSignals(True)
        (self.joint_button if mode == "joint" else self.range_button).setChecked(True)
        self.joint_button.blockSignals(False)

    def _suggested_fits_matching(self) -> dict[tuple[str, str], RangeFit]:
        """The analysis' own fits whose range is exactly a range in use (saves recomputing them)."""
        found = {}
        for g in self._analysis.gyros:
            for fit in g.range_fits:
                r = self._ranges.get(g.name, {}).get(fit.term)
                if r is not None and (r.tau_min, r.tau_max) == (fit.tau_min, fit.tau_max):
                    found[(g.name, fit.term)] = fit
        return found

    def _place_regions(self) -> None:
        """Regions and check boxes show the active gyro's ranges (no fit is triggered)."""
        gyro = self.active_gyro
        ranges = self._ranges.get(gyro, {})
        for t in TERMS:
            region, box, r = self.regions[t], self.checks[t], ranges.get(t)
            box.blockSignals(True)
            box.setChecked(bool(r and r.enabled))
            box.setEnabled(self._mode == "range" and r is not None)
            box.blockSignals(False)
            if r is None:
                region.hide()
                continue
            lo, hi = self._log_span(gyro)
            region.blockSignals(True)
            region.setBounds((lo - 0.3, hi + 0.3))
            region.setRegion((math.log10(r.tau_min), math.log10(r.tau_max)))
            region.blockSignals(False)
            region.setVisible(self._mode == "range" and r.enabled)
        self.plot.set_highlight(gyro or None)

    def _gyro_changed(self, name: str) -> None:
        if self._analysis is not None and name:
            self._place_regions()
            self._refresh()

    def _check_toggled(self, term: str, on: bool) -> None:
        gyro = self.active_gyro
        r = self._ranges[gyro][term]
        self._ranges[gyro][term] = r.switched(on)
        self._edited = True
        self.regions[term].setVisible(on and self._mode == "range")
        self._submit(final=True)

    def _dragged(self, term: str, final: bool) -> None:
        gyro = self.active_gyro
        lo, hi = self.regions[term].getRegion()
        old = self._ranges[gyro][term]
        self._ranges[gyro][term] = old.moved(10.0**lo, 10.0**hi)
        self._edited = True
        if final:
            self._preview.stop()
            self._submit(final=True)
        elif not self._preview.isActive():
            self._preview.start()

    def _submit(self, final: bool, gyros: list[str] | None = None) -> None:
        """Fit, in the worker, every enabled range whose fit is missing or was for another range."""
        if self._analysis is None:
            return
        jobs = []
        for name in gyros or [self.active_gyro]:
            allan = self._gyro(name).allan
            for t, r in self._ranges[name].items():
                fit = self._fits.get((name, t))
                done = isinstance(fit, RangeFit) and (fit.tau_min, fit.tau_max) == (r.tau_min, r.tau_max)
                if r.enabled and not done:
                    jobs.append((name, t, r.tau_min, r.tau_max, allan))
        if not jobs:
            self._refresh()
            if final:
                self._emit()
            return
        analysis = self._analysis
        job = fit_jobs(jobs)
        self._fitter.submit(lambda progress: (analysis, final, job(progress)))

    def _check_arrived(self, result) -> None:
        analysis, kind, value = result
        if analysis is not self._analysis:
            return
        if kind == "joints":
            self._joints = value
            self._simulated = None
            draw_simulated(self.plot, None, None)
        else:
            self._simulated = value
        self._refresh()
        self._emit()

    def _fits_arrived(self, result) -> None:
        analysis, final, fits = result
        if analysis is not self._analysis:
            return
        for gyro, term, fit in fits:
            self._fits[(gyro, term)] = fit
        self._refresh()
        if final:
            self._emit()

    def _shown(self, gyro, term: str) -> tuple[Coefficient | None, str, bool, str | None]:
        """What the table shows for one cell: (coefficient, tooltip, fitted, warning); a gyro with
        stuck or clipped samples has every fitted cell flagged first."""
        coefficient, note, fitted, warning = self._fitted_cell(gyro, term)
        warning = (self._data_warning(gyro) if fitted else None) or warning
        if self._kind is not GYRO:  # the accelerometer's name of the term; its data are in m/s^2
            note, warning = (self._accelerometer_words(term, text) for text in (note, warning))
        return coefficient, note, fitted, warning

    def _accelerometer_words(self, term: str, text: str | None) -> str | None:
        """``text`` of a fit on accelerometer data: the term by its IEEE Std 1293 name, a unit of the
        analysis in m/s (its deg read as m/s: B in m/s/h there, as the core fitted it)."""
        if text is None:
            return None
        text = text.replace(term.replace("_", " "), self._kind.term_name(term).replace("_", " "))
        return text.replace("deg", "m/s")

    def _data_warning(self, gyro) -> str | None:
        quality = self._analysis.quality
        stuck = None if quality is None else quality.stuck
        if stuck is None or self._analysis.gyros.index(gyro) not in stuck.gyros:
            return None
        return f"{gyro.name} has stuck or clipped samples (the note below says where): its terms are doubtful"

    def _fitted_cell(self, gyro, term: str) -> tuple[Coefficient | None, str, bool, str | None]:
        if self._mode == "joint":
            joint = self.joint(gyro.name)
            c = joint.terms[term]
            note = (
                f"joint weighted fit (octave grid) over τ = {joint.tau[0]:.3g} to {joint.tau[-1]:.3g} s, "
                f"χ² = {joint.chi2:.1f} for {joint.dof} dof, p = {joint.p_value:.2g}"
            )
            warning = joint.quality_note(gyro.name) if c.identified else None
            return c, note if c.identified else f"not identified by the {note}", c.identified, warning
        r = self._ranges[gyro.name][term]
        if not r.enabled:
            return None, "not fitted: tick the term and drag its range on the plot", False, None
        fit = self._fits.get((gyro.name, term))
        if isinstance(fit, str):
            return None, fit, False, None
        if fit is None:
            return None, "fitting...", False, None
        joint = self.joint(gyro.name)
        warning = few_points_warning(fit) or slope_warning(fit, joint) or share_warning(fit, joint)
        return fit.coefficient, range_note(fit, joint), True, warning

    def _refresh(self) -> None:
        if self._analysis is None:
            return
        self.table.set_cells((g.name, t, *self._shown(g, t)) for g in self._analysis.gyros for t in TERMS)
        active = self._gyro(self.active_gyro)
        notes = [self.joint(g.name).quality_note(g.name) for g in self._analysis.gyros]
        self.joint_controls.set_warnings([n for n in notes if n])
        draw_simulated(self.plot, self._analysis, self._simulated if self._mode == "joint" else None)
        if self._mode == "range":
            draw_joint(self.plot, None, active)
            fits = [
                self._fits.get((active.name, t)) for t, r in self._ranges[active.name].items() if r.enabled
            ]
            draw_range_lines(
                self.plot, active.name, [f for f in fits if isinstance(f, RangeFit)], TERM_COLORS
            )
        else:
            draw_range_lines(self.plot, active.name, [], TERM_COLORS)
            draw_joint(self.plot, self._analysis, active, TERM_COLORS, self._joints)

    def _emit(self) -> None:
        if self._analysis is not None:
            self.coefficients_changed.emit(self.payload())
