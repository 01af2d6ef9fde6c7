"""The Fusion tab: the paper's two virtual gyroscopes side by side on the user's data.

Left: the parameters (:mod:`~vgyro_gui.gui.fusion.params`). Right: the plots
(:mod:`~vgyro_gui.gui.fusion.plots`, filled while the filters run) over the results
(:mod:`~vgyro_gui.gui.fusion.results`: the ratio VG1/VG2, the 1-sigma table, the ARMA model). The tab is a
view of the workspace: it fuses the workspace's recording (cut by
:func:`~vgyro_gui.core.fusion.recording_input.fusion_input`, the policy of ``vgyro fuse``) with the settings,
terms and correlation of the workspace's :class:`~vgyro_gui.workspace.fusion_state.FusionState` (the
terms are the Allan tab's, with their source shown, and the user's edits; terms of another recording
are never used), and stores the result there. A new recording clears what was shown of the previous
one (rows, 1-sigma, plots) and a run still going for it is cancelled; its result, should it come, is
dropped (the run carries the workspace's generation). The run is the core's
:func:`~vgyro_gui.core.fusion.recording_input.fuse_input` in a :class:`~vgyro_gui.gui.workers.TaskRunner`; its
partial outputs (``on_partial``) are read there by a :class:`~vgyro_gui.gui.fusion.run_drawing.RunDrawing`
(the plots' levels, running 1-sigmas: nothing of the record's length is left for the GUI thread) and its
frames come back through :class:`_PartialRelay`; the run keeps no output series (``keep_outputs=False``),
and the result stored in the workspace holds only the rows the trade-off sweep reads
(:func:`~vgyro_gui.gui.fusion.run_drawing.slim_result`). A cancelled Allan analysis (the terms it waited
for) is said in the status line, and Run then analyses again. Live fusion of the stream: the
workspace's ``live.frames`` event (:meth:`FusionTab.feed_live`) and :mod:`~vgyro_gui.gui.fusion.live`.
The "Units" combo (:mod:`~vgyro_gui.gui.fusion.units`) sets the display unit of every plot, table and
text of the results; the run itself stays in deg/s.

The input is cut with the settings' ``segment`` ("static stretches only": ``fusion_input(rec,
segment="static")``) and, with ``temp_compensate`` and a temperature channel, each gyro's thermal model
removed (``core.thermal.compensated_input``); a change of either cuts again. An array board
(``FusionState.board``: "Board…", or ``vgyro gui --array DESC``) whose gyros the recording has is fused
per board axis (:func:`~vgyro_gui.core.array.fusion.fuse_board`, in the same worker, with progress,
Cancel and the generation): the channel picker groups the gyros by IMU, the IMUs whose three gyros are
ticked are fused (:mod:`~vgyro_gui.gui.fusion.board_channels`), the terms and edited correlation of the
channels are mapped onto each axis; the three axes show side by side (the results' "Board axes" page) and
the axis selector shows one axis's fusion in full. A refusal of the core (one sensor recorded twice, a K
left out that keeps the filters from settling) reaches the user as an ``error`` (the main window's
dialog), never a traceback. Live fusion is of the recording's gyros as given, not of a board."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, Qt, Signal, Slot
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QScrollArea,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.array.axis_map import AXES
from vgyro_gui.core.array.fusion import AxisFusion, ChannelNoise, fuse_board
from vgyro_gui.core.display_units import check_display_unit
from vgyro_gui.core.fusion.pipeline import FusionResult, PartialFusion, fusion_correlation
from vgyro_gui.core.fusion.recording_input import FusionInput, fuse_input, fusion_input
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.thermal import compensated_input, temperature_channel
from vgyro_gui.errors import DataError
from vgyro_gui.gui.analysis_service import AnalysisService
from vgyro_gui.gui.fusion.board_channels import board_of, ticked_imus
from vgyro_gui.gui.fusion.channels import FusionChannels
from vgyro_gui.gui.fusion.live import LiveFusion
from vgyro_gui.gui.fusion.params import FusionParamsPanel
from vgyro_gui.gui.fusion.partial_pacer import PartialPacer
from vgyro_gui.gui.fusion.plots import FusionPlots
from vgyro_gui.gui.fusion.report import FORMATS, export_run
from vgyro_gui.gui.fusion.results import FusionResults, setup_text
from vgyro_gui.gui.fusion.run_drawing import (
    FinishedDrawing,
    PreviewFrame,
    RunDrawing,
    drawing_of,
    slim_result,
)
from vgyro_gui.gui.fusion.units import remember_units, units_combo
from vgyro_gui.gui.widgets.channel_picker import board_groups
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.array_description import read_array_description
from vgyro_gui.workspace.model import Workspace
from vgyro_gui.workspace.terms import TermSet

PANEL_WIDTH = 380
EXPORT_FILTER = "HTML report (*.html);;JSON (*.json);;CSV table (*.csv)"
BOARD_FILTER = "Array description (*.toml *.json);;All files (*)"
NO_BOARD = "No board: the gyros are fused as they are."
#: the status once the Allan analysis the tab waits for is cancelled
ANALYSIS_CANCELLED = (
    "The Allan analysis was cancelled, so there are no noise terms to fuse with: Run (Ctrl+R) analyses"
    " the recording again, then fuses it."
)


@contextmanager
def _left_out_explained(zero_k: list[str]):
    """A Kalman gain that does not settle because of gyros whose K is 0 (``zero_k``: a bound left
    out, or none known) is the user's choice, not a bug: said as a ``DataError`` with what to do."""
    try:
        yield
    except (ValueError, DataError) as exc:  # core.failures says a ValueError as a DataError
        if not zero_k or "does not converge" not in str(exc):
            raise
        raise DataError(
            f"{exc}: K is 0 for {', '.join(zero_k)} (left out), so their bias has no random walk and"
            " the filters do not settle; use the 2σ bound (K bounds) or type a K"
        ) from exc


class _PartialRelay(QObject):
    """Carries partial outputs from the worker thread to the GUI thread, tagged with the run number."""

    partial = Signal(int, object)


class FusionTab(QWidget):
    """Run VG1 and VG2 on the loaded recording, show why the ratio is what it is, fuse live data."""

    error = Signal(str)
    #: a run finished (its FusionResult), for whoever wants the numbers (tests, the main window)
    fusion_finished = Signal(object)
    #: an array board was fused: its AxisFusion per board axis (x, y, z)
    board_finished = Signal(object)
    #: the current run's outputs so far (a run_drawing.PreviewFrame) were drawn
    partial_shown = Signal(object)

    def __init__(
        self,
        parent: QWidget | None = None,
        workspace: Workspace | None = None,
        service: AnalysisService | None = None,
    ) -> None:
        super().__init__(parent)
        self.workspace = workspace if workspace is not None else Workspace()
        self._analyses = service if service is not None else AnalysisService(self.workspace, self)
        self._analyses.failed.connect(self._on_analysis_failed)
        self._analyses.cancelled.connect(self._on_analysis_cancelled)
        self.state = self.workspace.fusion
        self.recording: Recording | None = None
        self._input: FusionInput | None = None
        # the last computed correlation: ((input, samples, detrend order) it is of, rho)
        self._computed_rho: tuple[tuple, np.ndarray | None] = ((None, 0, None), None)
        self._run_number = 0
        self._segment = self.state.settings.segment  # the segment the input was cut with
        self._compensated = False  # and whether the thermal drift was removed from it
        #: the board fused (its IMUs ticked) when the recording is of the state's board, and its axes
        self.board = None
        self.board_axes: tuple[AxisFusion, ...] = ()
        self._board_drawings: tuple[FinishedDrawing, ...] = ()
        self._run_when_ready = False
        self._runner = TaskRunner(self)
        self._runner.progress.connect(self._on_progress)
        self._runner.finished.connect(self._on_finished)
        self._runner.failed.connect(self._on_failed)
        self._runner.cancelled.connect(self._on_cancelled)
        self._runner.running_changed.connect(self._sync_buttons)
        self._correlation_runner = TaskRunner(self)
        self._correlation_runner.finished.connect(self._on_correlation)
        self._relay = _PartialRelay(self)
        self._relay.partial.connect(self._on_partial)
        self._partials = PartialPacer(self._draw_partial, lambda: self._runner.running, self)

        self.params = FusionParamsPanel(self.state)
        self.params.invalid.connect(lambda message: self._show_status(f"Not used: {message}"))
        self.state.settings_changed.connect(lambda _settings: self._on_params_changed())
        self.state.board_changed.connect(lambda _board: self._reopen())
        self.state.terms_changed.connect(lambda _terms: self._on_params_changed(refresh=False))
        self.state.correlation_changed.connect(lambda _rho: self._on_params_changed(refresh=False))
        self.params.recompute_correlation.connect(self._refresh_correlation)
        self.plots = FusionPlots()
        self.live = LiveFusion()
        self.plots.addTab(self.live, "Live")
        self.live.status.connect(self._show_status)
        self.results = FusionResults()
        self._done_text: str | None = None  # the status line of the last run, while it is shown
        self._build_layout()
        self.set_units(self.units.currentText())
        self._sync_buttons(False)
        self.workspace.recording_changed.connect(self._open)
        self.workspace.noise_terms_changed.connect(self._on_terms)
        self.workspace.fusion_changed.connect(self._on_fusion_changed)
        self.workspace.live.frames.connect(self.feed_live)

    def _build_layout(self) -> None:
        self.run_button = QPushButton("Run VG1 + VG2")
        self.run_button.setToolTip("Run both virtual gyroscopes with these parameters (Ctrl+R)")
        self.run_button.clicked.connect(self.run)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop the run (the last results stay)")
        self.cancel_button.clicked.connect(self._runner.cancel)
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setTextVisible(False)
        self.progress.setMaximumHeight(10)
        self.status = QLabel("Open a static recording to fuse its gyros.")
        self.status.setWordWrap(True)
        self.live_toggle = QCheckBox("Live fusion")
        self.live_toggle.setToolTip("Fuse the Acquisition tab's stream with the latest run's parameters")
        self.live_toggle.toggled.connect(self._on_live_toggled)
        self.export_button = QPushButton("Export…")
        self.export_button.setToolTip("Save the last run: an HTML report with its plots, JSON, or CSV")
        self.export_button.clicked.connect(self.export)
        self.units = units_combo()
        self.units.currentTextChanged.connect(self._on_units_chosen)
        units_label = QLabel("Units")
        units_label.setToolTip(self.units.toolTip())

        controls = QVBoxLayout()
        buttons = QHBoxLayout()
        buttons.addWidget(self.run_button, 1)
        buttons.addWidget(self.cancel_button)
        self.channels = FusionChannels()
        self.channels.selection_changed.connect(lambda _: self.recording is not None and self._reopen())
        buttons.addWidget(self.channels)
        controls.addLayout(buttons)
        # here, not in the plot tabs' corner: there they took the width the page tabs need (the
        # Response and Trade-off pages were out of reach at 1280 px)
        more = QHBoxLayout()
        more.addWidget(self.live_toggle)
        more.addStretch(1)
        more.addWidget(units_label)
        more.addWidget(self.units)
        more.addWidget(self.export_button)
        controls.addLayout(more)
        self.board_label = QLabel(NO_BOARD)
        self.board_label.setWordWrap(True)
        self.board_button = QPushButton("Board…")
        self.board_button.setToolTip(
            "Open an array description ([[imus]]: a frame description or a TOML/JSON file): the IMUs'\n"
            "gyros are mapped into the first IMU's frame and fused once per board axis"
        )
        self.board_button.clicked.connect(self.choose_board)
        self.axis_combo = QComboBox()
        self.axis_combo.addItems([f"board {a}" for a in AXES])
        self.axis_combo.setToolTip("Which board axis the plots and the 1σ tables show")
        self.axis_combo.currentIndexChanged.connect(self._show_axis)
        self.axis_combo.setEnabled(False)
        self.axis_combo.setVisible(False)  # with a board only
        board_row = QHBoxLayout()
        board_row.addWidget(self.board_label, 1)
        board_row.addWidget(self.axis_combo)
        board_row.addWidget(self.board_button)
        controls.addLayout(board_row)
        controls.addWidget(self.progress)
        controls.addWidget(self.status)
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.params)
        scroll.setFrameShape(QScrollArea.NoFrame)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        left = QWidget()
        left.setFixedWidth(PANEL_WIDTH)
        left_layout = QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 4, 0)
        left_layout.addLayout(controls)
        left_layout.addWidget(scroll, 1)
        self.plots.setUsesScrollButtons(True)  # pages that do not fit are reached by the arrows
        self.plots.setElideMode(Qt.ElideNone)
        right = QSplitter(Qt.Vertical)
        right.addWidget(self.plots)
        right.addWidget(self.results)
        right.setStretchFactor(0, 3)
        right.setStretchFactor(1, 1)
        right.setSizes([470, 280])
        layout = QHBoxLayout(self)
        layout.addWidget(left)
        layout.addWidget(right, 1)

    @property
    def running(self) -> bool:
        """Whether a fusion run is in progress."""
        return self._runner.running

    @property
    def last_run(self) -> FusionResult | None:
        """The workspace's latest fusion result (the one the plots, table and report show)."""
        return self.workspace.fusion_result

    # -------------------------------------------------------- main window API
    def set_recording(self, recording: Recording) -> None:
        """Open ``recording`` in the workspace (every view follows; this tab fuses it once its noise
        terms are known)."""
        self.workspace.set_recording(recording)

    def _open(self, recording: Recording) -> None:
        """The workspace opened ``recording`` (its state for the old one is already forgotten): show
        nothing of the previous one, then fuse this one once its terms are known."""
        self._runner.cancel()
        self._run_number += 1  # the old run's partial outputs are not drawn
        self._partials.drop()
        self.progress.setValue(0)
        self.plots.clear_results()
        self.results.clear()
        self.recording, self._input = None, None
        self._show_board_axes(())
        self.params.set_recording_shape((), 0)
        self._segment = self.state.settings.segment
        self._compensated = self.state.settings.temp_compensate and temperature_channel(recording) is not None
        self.params.set_temperature_channel(temperature_channel(recording))
        try:
            whole = fusion_input(recording, segment=self._segment)
            if self._compensated:  # each gyro's thermal model out first (its notes are the status')
                whole, thermal_notes = compensated_input(whole, recording, self._segment)
                whole = replace(whole, note="; ".join(n for n in (whole.note, *thermal_notes) if n))
            given = self.channels.narrow(recording, whole)  # the gyros ticked
        except DataError as exc:
            self._show_status(f"Fusion: {exc}")
            return
        self.board = board_of(self.state.board, whole.names)
        if self.board is not None:  # every channel, grouped by IMU; the IMUs ticked are fused
            groups, notes = board_groups(self.board, whole.names)
            self.channels.set_groups(groups, notes)
            self.board = ticked_imus(self.board, whole.names, self.channels.selected())
            given = whole
        elif self.channels.grouped:  # the board is gone: the plain list, the ticks kept
            self.channels.set_names(whole.names, self.channels.selected())
        self._show_board_label()
        self.recording, self._input = recording, given
        self.params.set_recording_shape(given.names, given.samples)
        self.plots.set_names(given.names)
        self._refresh_correlation()
        self._run_when_ready = True
        terms = self.workspace.terms_for_fusion()
        if terms is not None:
            self._on_terms(terms)
            return
        note = f" ({given.note})" if given.note else ""
        self._show_status(f"Waiting for the noise terms of this recording (its Allan analysis){note}…")
        if not self._analyses.running_for(recording):
            self._analyses.request(recording, self.workspace.request)

    def _reopen(self) -> None:
        """Cut the workspace's recording again (another segment, board or choice of gyros)."""
        if self.workspace.recording is not None:
            self._open(self.workspace.recording)

    def choose_board(self) -> None:
        """Ask for an array description and fuse per board axis with it (Cancel: no board)."""
        path, _ = QFileDialog.getOpenFileName(self, "Array description", "", BOARD_FILTER)
        if path:
            self.set_board_file(path)
        elif self.state.board is not None:
            self.state.set_board(None)

    def set_board_file(self, path: str | Path) -> None:
        """Read the array description ``path`` into the state (a bad one: ``error``, the board kept)."""
        try:
            board = read_array_description(path)
        except DataError as exc:
            self.error.emit(str(exc))
            return
        self.state.set_board(board)

    def _show_board_label(self) -> None:
        board = self.state.board
        if board is None:
            text = NO_BOARD
        elif self.board is None:
            text = f"Board {Path(board.source).name}: not this recording's channels (fused as they are)."
        else:
            text = (
                f"Board {Path(board.source).name}: {len(self.board.imus)} of {len(board.imus)} IMUs"
                " ticked, fused per board axis (IMU frame of the first)."
            )
        self.board_label.setText(text)
        self.axis_combo.setVisible(self.board is not None)

    def _on_terms(self, terms: TermSet | None) -> None:
        """The workspace's noise terms changed: use them if they are of this recording."""
        rec, given = self.recording, self._input
        if terms is None or rec is None or given is None:
            return
        if not terms.belongs_to(rec):
            where = "another recording" if terms.recording is None else terms.recording.label()
            self._show_status(f"The Allan tab's noise terms are of {where}, not of this recording: not used.")
            return
        try:
            values = terms.for_names(given.names)
        except DataError as exc:
            self._show_status(f"Noise terms not used: {exc}")
            return
        restoring = self.state.pending_terms is not None
        self.params.set_terms(values, f"{terms.describe()}; edit to override.")
        if self._run_when_ready or restoring:
            self.run()
        else:
            self._show_status(f"Noise terms updated ({terms.describe()}): Run to apply them.")

    def _on_fusion_changed(self, result: FusionResult | None) -> None:
        if result is None:  # forgotten with its recording
            self.plots.clear_results()
            self.results.clear()

    def _on_analysis_failed(self, message: str, live: bool) -> None:
        if not live and self.recording is not None and not self.params.has_terms():
            self._show_status(f"No noise terms to fuse with: the Allan analysis failed ({message}).")

    def _on_analysis_cancelled(self) -> None:
        if not self._analyses.job_is_live() and self.recording is not None and not self.params.has_terms():
            self._show_status(ANALYSIS_CANCELLED)

    def session_state(self) -> dict:
        """The parameters, terms and edited correlation, JSON-ready (:meth:`FusionState.to_session`)."""
        return self.state.to_session()

    def restore_session(self, state: dict) -> None:
        """Apply a :meth:`session_state`: the settings at once, the edited terms and correlation over
        the next recording's (then the tab runs with them)."""
        self.state.restore(state)

    @Slot(object, object, float)
    def feed_live(self, t: np.ndarray, block: np.ndarray, rate_hz: float) -> None:
        """New live frames (block: k x n deg/s, new frames only) of the workspace's live source."""
        self.live.feed(t, block, rate_hz)

    def export(self) -> None:
        """Ask for a file and export the last run as HTML (with figures), JSON or CSV."""
        if self.last_run is None:
            self.error.emit("Nothing to export yet: run the fusion first.")
            return
        path, _ = QFileDialog.getSaveFileName(self, "Export fusion", "fusion_report.html", EXPORT_FILTER)
        if path:
            self.export_to(path)

    def export_to(self, path: str | Path) -> None:
        """Export the last run to ``path`` (format from the suffix: .html, .json or .csv), in deg/s
        whatever the display unit (the report's figures are drawn in deg/s for it)."""
        if self.last_run is None:
            self.error.emit("Nothing to export yet: run the fusion first.")
            return
        source = (
            str(self.recording.path) if self.recording is not None and self.recording.path else "live data"
        )
        shown = self.units.currentText()
        self.plots.set_units("deg/s")  # the report is in deg/s throughout, its figures too
        try:
            export_run(path, self.last_run, self.plots.figures(), source)
        except DataError as exc:
            self.error.emit(str(exc))
            return
        finally:
            self.plots.set_units(shown)
        self._show_status(f"Exported {FORMATS[Path(path).suffix.lower()]} to {path}")

    def shutdown(self) -> None:
        """Cancel and wait for every worker and the live filter thread."""
        self.live.shutdown()
        self.plots.tradeoff.shutdown()
        self._runner.shutdown()
        self._correlation_runner.shutdown()
        self._analyses.shutdown()

    def set_units(self, units: str) -> None:
        """Show the plots, the results and the live view in the display unit ``units`` (one of
        ``core.display_units.DISPLAY_UNITS``), for the last run and the next ones, without running again."""
        check_display_unit(units)
        if self.units.currentText() != units:
            self.units.setCurrentText(units)  # comes back here through _on_units_chosen
            return
        self.plots.set_units(units)
        self.results.set_units(units)
        self.live.set_units(units)
        if self.last_run is not None and self.status.text() == self._done_text:  # still shown
            self._show_done(self.last_run)

    def _on_units_chosen(self, units: str) -> None:
        remember_units(units)
        self.set_units(units)

    def _show_done(self, r: FusionResult) -> None:
        self._show_status(f"Done. {setup_text(r, self.units.currentText())}{self._motion_warning()}")
        self._done_text = self.status.text()

    def _motion_warning(self) -> str:
        """' ⚠ ...' when the samples fused hold motion (core.motion): their 1σ then count the turns as
        drift, which the Allan and fusion statistics of a static record do not mean."""
        quality = None if self._input is None else self._input.quality
        motion = None if quality is None else quality.motion
        if motion is None or not motion.count or quality.segment == "static":
            return ""
        seconds, plural = motion.moving_rows / quality.rate_hz, "es" if motion.count != 1 else ""
        return (
            f" ⚠ The record moves ({motion.count} stretch{plural}, {seconds:.1f} s): fused as drift, so"
            " these 1σ are not the gyros' static noise; Segment: 'Static stretches only' leaves them out."
        )

    # --------------------------------------------------------------- running
    @Slot()
    def run(self) -> None:
        """Run VG1 and VG2 with the current parameters (a run in progress is superseded)."""
        rec, given = self.recording, self._input
        if rec is None or given is None:
            self.error.emit("Open a static recording first (File > Open, or the sample recording).")
            return
        if not self.params.has_terms() or self.state.pending_correlation is not None:
            self._run_when_ready = True  # runs when the terms, or the session's edited correlation, arrive
            if not self.params.has_terms() and not self._analyses.running_for(rec):  # e.g. after a Cancel
                self._show_status("Analysing the recording again for its noise terms (Allan tab)…")
                self._analyses.request(rec, self.workspace.request)
            return
        self._run_when_ready = False
        settings = self.state.settings
        samples, clipped = self.params.samples_to_use()
        part = given.first(samples)  # its rows at rest too: the duplicates check leaves the motion out
        options, terms, rho = settings.options(), self.state.terms, self.params.rho_box.edited()
        options = replace(options, keep_outputs=False)  # the worker's RunDrawing reads the partials instead
        still = [t.name for t in terms if t.K_deg_h15 == 0]
        if still and options.omega_std is None and options.bandwidth_hz is None:
            self.error.emit(
                f"K is 0 for {', '.join(still)} (left out or not available): the default ω step"
                " K_min √T would be 0 and the filters would not move; set a bandwidth or an ω step σ'."
            )
            return
        (of, rows, order), computed = self._computed_rho
        computed = computed if of is given and (rows, order) == (samples, options.detrend_order) else None
        self._run_number += 1
        self._partials.drop()  # a kept partial of the run before is not drawn
        number, relay, generation = self._run_number, self._relay, self.workspace.generation
        if self.board is not None:
            board_options = replace(options, keep_outputs=True, keep_further=False)  # drawing_of reads them
            self._run_board(part, board_options, ChannelNoise(part.names, terms, rho), generation)
            return

        def job(progress):
            drawing = RunDrawing()  # what the plots need, made here from each partial, not on the GUI thread

            def show(partial: PartialFusion) -> None:
                drawn = drawing.take(partial)  # outside the guard: its own failures stay bugs
                try:
                    relay.partial.emit(number, drawn)
                except RuntimeError:  # "Signal source has been deleted": the window closed during the run
                    raise Cancelled() from None  # the runner's own signals are gone too: it ends quietly

            known = {"correlation": rho, "computed_correlation": computed}
            with _left_out_explained(still):
                r = slim_result(fuse_input(part, options, terms, progress, on_partial=show, **known))
            return generation, r, drawing.finish(r)

        self._runner.submit(job)
        more = f" (asked {settings.samples:,}; the recording has {given.samples:,})" if clipped else ""
        self._show_status(f"Running VG1 then VG2 on {samples:,} samples{more}…")
        self.results.show_running("Running…")

    def _run_board(self, part: FusionInput, options, noise: ChannelNoise, generation: int) -> None:
        """Fuse ``part`` per axis of the board (its IMUs ticked) in the worker: ``(generation, axes)``."""
        board = self.board
        if len(board.imus) < 2:
            self.error.emit(
                f"Tick the gyros of at least 2 IMUs of {Path(board.source).name} to fuse the board."
            )
            return
        where = str(part.path) if part.path is not None else "the recording"
        still = [t.name for t in noise.terms if t.K_deg_h15 == 0]

        def job(progress):
            with _left_out_explained(still):
                axes = fuse_board(part, board, options, noise, progress, where=where)
            drawings = tuple(drawing_of(a.result) for a in axes)  # its outputs, then let go
            return generation, tuple(replace(a, result=slim_result(a.result)) for a in axes), drawings

        self._runner.submit(job)
        self._show_status(
            f"Running VG1 then VG2 on each board axis of {len(board.imus)} IMUs, {part.samples:,} samples…"
        )
        self.results.show_running("Running the board's x, y and z…")

    def _show_board_axes(
        self, axes: tuple[AxisFusion, ...], drawings: tuple[FinishedDrawing, ...] = ()
    ) -> None:
        self.board_axes, self._board_drawings = tuple(axes), tuple(drawings)
        self.results.show_board(self.board_axes)
        self.axis_combo.setEnabled(bool(axes))

    def _show_axis(self, index: int) -> None:
        """Show the board axis ``index``'s fusion in the plots and the 1σ tables."""
        if 0 <= index < len(self.board_axes):
            self.plots.set_names(self.board_axes[index].result.names)  # the IMUs' signed gyros
            self._show_run(self.board_axes[index].result, self._board_drawings[index])
            self.results.tables.setCurrentIndex(2)

    @Slot(int, object)
    def _on_partial(self, number: int, frame: PreviewFrame) -> None:
        if number == self._run_number and self._runner.running:
            self._partials.offer(frame)

    def _draw_partial(self, frame: PreviewFrame) -> None:
        self.plots.show_partial(frame)
        self.partial_shown.emit(frame)

    def _on_progress(self, fraction: float) -> None:
        self.progress.setValue(int(1000 * fraction))

    def _on_finished(self, done: tuple[int, FusionResult | tuple[AxisFusion, ...], object]) -> None:
        generation, r, drawing = done
        if not self.workspace.is_current(generation):  # a run for a recording closed since
            return
        self.progress.setValue(1000)
        if isinstance(r, tuple):  # a board: every axis side by side, the chosen one in full
            self._show_board_axes(r, drawing)
            self._show_axis(self.axis_combo.currentIndex())
            self.board_finished.emit(self.board_axes)
            return
        self._show_run(r, drawing)
        columns = self.channels.indices_of(r.names)  # live fusion fuses the stream's same gyros
        self.live.set_models(
            r.vg1_model, r.vg2_model, r.rate_hz, columns, columns and len(self.channels.names)
        )
        self.fusion_finished.emit(self.last_run)

    def _show_run(self, r: FusionResult, drawing: FinishedDrawing) -> None:
        """Show one fusion (the recording's, or a board axis's) and make it the workspace's result."""
        self.workspace.set_fusion_result(r)
        self.plots.show_result(r, drawing)
        self.results.show_result(r)
        self.params.set_omega_hint(r.omega_std)
        self.params.bandwidth.show_result(r)
        self._show_done(r)

    def _on_failed(self, message: str) -> None:
        self.progress.setValue(0)
        self._show_status(f"Fusion failed: {message}")
        self.results.show_stopped("The run failed (the reason is on the left).")
        self.error.emit(message)

    def _on_cancelled(self) -> None:
        self.progress.setValue(0)
        self._show_status("Cancelled. The plots show what was filtered before the cancel.")
        self.results.show_stopped("Cancelled.")

    def _on_params_changed(self, refresh: bool = True) -> None:
        compensate = self.state.settings.temp_compensate and self.params.temp_compensate.isEnabled()
        if self.state.settings.segment != self._segment or compensate != self._compensated:
            self._reopen()  # other samples: cut again, correlation and run with them
            return
        if refresh and self.state.correlation is None:
            self._refresh_correlation()  # the samples or the detrend may have changed
        if self.last_run is not None and not self._runner.running:
            self._show_status("Parameters changed: Run (Ctrl+R) to update the results.")

    def _refresh_correlation(self) -> None:
        """Compute the correlation shown in the parameters, in a worker (it reads every sample)."""
        if self._input is None:
            return
        samples, _ = self.params.samples_to_use()
        order = self.state.settings.detrend_order
        data = self._input.data[:samples]
        key = (self._input, samples, order)
        self._correlation_runner.submit(lambda progress: (key, fusion_correlation(data, order)))

    def _on_correlation(self, computed: tuple[tuple, np.ndarray]) -> None:
        key, rho = computed
        if self._input is None or key[0] is not self._input or rho.shape != (len(self._input.names),) * 2:
            return
        self._computed_rho = (key, rho)  # what a run on the same samples and detrend reuses
        self.params.set_correlation(rho)
        pending = self.state.take_pending_correlation(len(self._input.names))
        if pending is not None:
            self.state.set_correlation(pending)
        if self._run_when_ready and self.params.has_terms():
            self.run()

    def _on_live_toggled(self, on: bool) -> None:
        self.live.set_enabled(on)
        if on:
            self.plots.setCurrentWidget(self.live)

    def _sync_buttons(self, running: bool) -> None:
        self.cancel_button.setEnabled(running)
        self.run_button.setText("Restart" if running else "Run VG1 + VG2")

    def _show_status(self, message: str) -> None:
        self.status.setText(message)
