"""The Allan tab: Allan deviation of each gyro with confidence bands and an interactive noise-term fit.

Layout: the log-log plot (a :class:`~vgyro_gui.gui.widgets.allan_plot.AllanPlot`) with the
coefficient table under it on the left; on the right the analysis controls
(:mod:`vgyro_gui.gui.allan.controls`), the fit panel (:mod:`vgyro_gui.gui.allan.fit_panel`), with a
temperature channel the rate against temperature (:mod:`vgyro_gui.gui.allan.thermal_panel`) and, for
an array board, its summary (:mod:`vgyro_gui.gui.allan.array_panel`). The tab is a view of the
workspace's :class:`~vgyro_gui.workspace.allan_state.AllanState`. Every analysis runs in a
:class:`~vgyro_gui.gui.workers.TaskRunner`; the latest request wins.

Sensor kind (the state's ``kind``, chosen beside the channel boxes when the recording has
accelerometers): the gyros are the workspace's analysis; the accelerometer axes are the tab's own
(:mod:`.channel_analysis`), drawn, fitted, tabulated and exported in their units and IEEE Std 1293
names. The terms published to the workspace (the Fusion tab's) are only ever the gyros': while the
tab shows accelerometers it publishes nothing and the workspace publishes a new gyro analysis' own
terms itself (``AllanState.terms_publisher``). Each kind keeps its fit view (ranges, mode) across a
switch.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QFileDialog,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QSplitter,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.channel_kinds import ACCELEROMETER, GYRO, channel_recording
from vgyro_gui.errors import DataError
from vgyro_gui.gui.allan.array_panel import ArrayPanel
from vgyro_gui.gui.allan.channel_analysis import ChannelAnalysis
from vgyro_gui.gui.allan.comparison import ComparisonPanel
from vgyro_gui.gui.allan.controls import AllanControls
from vgyro_gui.gui.allan.deviation_panel import DeviationPanel
from vgyro_gui.gui.allan.export import (
    EXPORT_FILTERS,
    default_export_path,
    export_file,
    remember_export_folder,
)
from vgyro_gui.gui.allan.fit_panel import FitPanel
from vgyro_gui.gui.allan.kalibr_export import PENDING
from vgyro_gui.gui.allan.thermal_panel import ThermalPanel
from vgyro_gui.gui.allan.unit_offer import UnitOffer
from vgyro_gui.gui.analysis_service import AnalysisService
from vgyro_gui.gui.widgets.allan_plot import AllanPlot
from vgyro_gui.gui.widgets.palette import gyro_colours
from vgyro_gui.gui.widgets.scroll_row import scroll_row
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.results import CoefficientExport
from vgyro_gui.workspace.board_source import board_of_format
from vgyro_gui.workspace.model import Workspace
from vgyro_gui.workspace.terms import term_set_from

#: lines of the status and notes under the table before they scroll
STATUS_LINES = 5
#: the Allan plot's legend shows while it is at most this share of the plot's height (the lower
#: left, under the curves' start; 24 gyros' entries covered them, and the Show row names them too)
LEGEND_SHARE = 0.5
#: the Allan plot's and the coefficient table's least heights, px (a table of more rows scrolls)
PLOT_MIN_HEIGHT = 240
TABLE_MIN_HEIGHT = 90
#: the coefficient table's share of the plot-and-table height at most when a recording opens (24
#: gyros' rows scroll there; the plot, what the tab is for, keeps the larger part; the splitter moves)
TABLE_SHARE = 0.4
#: a change of the controls re-runs the analysis after this quiet time (ms)
RERUN_DELAY_MS = 250


class AllanTab(QWidget):
    """Allan deviation, slope fits and joint fit of a recording's gyros: a view of the workspace's
    recording and analysis, which publishes the noise terms it shows to the workspace
    (:class:`~vgyro_gui.workspace.terms.TermSet`, with their source and recording).

    Signals
    -------
    error(str) : a message for the error dialog.
    noise_terms_changed(payload) : the coefficients in the table changed (a finished drag, a mode
        switch, a new analysis). ``payload`` is a tuple with one ``(name, NoiseTerms)`` pair per gyro,
        in the recording's column order: ``name`` the gyro's column name, ``NoiseTerms`` its five
        :class:`~vgyro_gui.core.noise.terms.Coefficient` in IEEE Std 952 customary units (Q deg,
        N deg/h^0.5, B deg/h, K deg/h^1.5, R deg/h^2) with 1-sigma. In slope-fit mode a term whose
        box is not ticked (or whose range holds no point) has ``value None`` and no bound; in joint
        mode a term the fit does not identify has ``value None`` and a 2-sigma ``upper_bound``.
        ``dict(payload)`` maps names to terms.
    analysis_ready(RecordingAnalysis) : a new analysis is drawn.
    reinterpret_requested(units, data_type) : the user says the recording's file holds ``data_type``
        ("rate", "angle", "delta-angle") in ``units`` (deg/s, rad/s, deg/h; deg or rad for angles):
        the file should be read again that way and given to :meth:`set_recording`, or, if that
        fails, :meth:`reset_file_format` called.
    """

    error = Signal(str)
    noise_terms_changed = Signal(object)
    analysis_ready = Signal(object)
    reinterpret_requested = Signal(str, str)
    #: the path of an export written (curves and the Kalibr file: once their worker is done)
    exported = Signal(str)

    def __init__(
        self,
        parent: QWidget | None = None,
        workspace: Workspace | None = None,
        service: AnalysisService | None = None,
    ) -> None:
        super().__init__(parent)
        self.workspace = workspace if workspace is not None else Workspace()
        self.recording = None
        self._pending_live = None
        self._started = 0.0
        self.plot = AllanPlot(legend_share=LEGEND_SHARE)  # the Show row names the gyros in their colours
        self.state = self.workspace.allan
        self.controls = AllanControls(state=self.state)
        self.fit_panel = FitPanel(self.plot)
        #: the workspace's analysis runner (shared with the Fusion tab in the main window)
        self.runner = service if service is not None else AnalysisService(self.workspace, self)
        self.runner.progress.connect(lambda f: self.progress.setValue(int(1000 * f)))
        self.runner.failed.connect(self._analysis_failed)
        self.runner.cancelled.connect(self._analysis_cancelled)
        self.runner.running_changed.connect(self._running_changed)
        self._exports = TaskRunner(self)  # the exports that read every sample (curves, Kalibr)
        self._exports.finished.connect(lambda done: self._exported(*done))
        self._exports.failed.connect(self.error.emit)
        self.workspace.recording_changed.connect(self._open)
        self.workspace.analysis_changed.connect(self._analysis_done)
        self.workspace.live.recording_changed.connect(self.follow_live)
        self.state.settings_changed.connect(lambda s: self.deviations.select(s.deviation))
        self._rerun = QTimer(self, singleShot=True, interval=RERUN_DELAY_MS)
        self._rerun.timeout.connect(lambda: self.analyse())
        self.controls.request_changed.connect(self._schedule)
        self.controls.units_changed.connect(self.plot.set_units)
        self.controls.units_changed.connect(self.fit_panel.table.set_units)
        self.controls.file_format_changed.connect(self.reinterpret_requested.emit)
        self.fit_panel.coefficients_changed.connect(self._publish_terms)
        self.fit_panel.gyro_combo.currentTextChanged.connect(lambda _name: self.store_state())
        self.deviations = DeviationPanel(self)
        self.array_panel = ArrayPanel(self)
        self.thermal_panel = ThermalPanel(self)
        self._wire_kinds()
        # the comparison page: other recordings beside this one (gui.allan.comparison)
        self.comparison = ComparisonPanel(self)
        self.comparison.error.connect(self.error.emit)
        self.workspace.comparison.changed.connect(lambda members: members and self.show_comparison())
        self.unit_offer = UnitOffer(self)  # "Read as rad/s" when the levels suggest it
        self.unit_offer.chosen.connect(lambda unit: self.reinterpret_requested.emit(unit, "rate"))
        self._build()

    def _build(self) -> None:
        self.show_row = QHBoxLayout()
        self.show_row.addWidget(QLabel("Show:"))
        self._show_boxes: dict[str, QCheckBox] = {}
        self.progress = QProgressBar(minimum=0, maximum=1000, textVisible=False)
        self.progress.setMaximumWidth(160)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop the analysis running (the last results stay)")
        self.cancel_button.clicked.connect(self.cancel)
        self.follow = QCheckBox("Follow live recording", checked=self.state.follow_live)
        self.follow.toggled.connect(self._follow_toggled)
        self.follow.setToolTip(
            "Re-analyse the recording of the Acquisition tab every few seconds as it grows"
        )
        self.export_button = QPushButton("Export...")
        self.export_button.setToolTip(
            "Save the coefficients (CSV, JSON, Kalibr imu.yaml), the plot (PNG, SVG) or the report (HTML:"
            " of the comparison when its page is shown)"
        )
        self.export_button.clicked.connect(self.export)
        top = QHBoxLayout()
        top.addWidget(self.controls.kind_row)  # gyros or accelerometers, beside the channel boxes
        self.show_row.addStretch(1)
        top.addWidget(scroll_row(self.show_row), 1)  # many gyros scroll, not widen the window
        for w in (self.progress, self.cancel_button, self.follow, self.export_button):
            top.addWidget(w)
        self._running_changed(False)
        self.status = QLabel("Open a recording (File > Open) to see its Allan deviation")
        self.status.setWordWrap(True)
        self.status.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)
        self.status.setStyleSheet("color: #444444;")
        self.status.setTextInteractionFlags(Qt.TextSelectableByMouse)
        status_box = QScrollArea()  # many gyros' notes scroll here; they never squeeze the plot
        status_box.setWidget(self.status)
        status_box.setWidgetResizable(True)
        status_box.setFrameShape(QScrollArea.NoFrame)
        status_box.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        status_box.setMaximumHeight(STATUS_LINES * self.status.fontMetrics().lineSpacing() + 6)
        left = QWidget()
        left_layout = QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        left_layout.addLayout(top)
        self._table_box = table_box = QScrollArea()  # 24 gyros' rows scroll; the plot keeps its height
        table_box.setWidget(self.fit_panel.table)
        table_box.setWidgetResizable(True)
        table_box.setFrameShape(QScrollArea.NoFrame)
        table_box.setMinimumHeight(TABLE_MIN_HEIGHT)
        self.plot.setMinimumHeight(PLOT_MIN_HEIGHT)
        self._plot_and_table = plot_and_table = QSplitter(Qt.Vertical)
        plot_and_table.addWidget(self.plot)
        plot_and_table.addWidget(table_box)
        plot_and_table.setStretchFactor(0, 1)
        plot_and_table.setChildrenCollapsible(False)
        self.pages = QTabWidget()  # this recording's analysis, and the comparison
        self.pages.addTab(plot_and_table, "This recording")
        self.pages.addTab(self.comparison, "Comparison")
        left_layout.addWidget(self.pages, 1)
        left_layout.addWidget(status_box)
        self._status_box = status_box  # this recording's notes: hidden on the comparison page
        self.pages.currentChanged.connect(self._page_changed)
        self.fit_group = fit_group = QGroupBox(_FIT_TITLE[self.state.settings.kind])
        left_layout.addWidget(self.unit_offer)
        QVBoxLayout(fit_group).addWidget(self.fit_panel)
        side = QWidget()
        side_layout = QVBoxLayout(side)
        side_layout.setContentsMargins(4, 0, 4, 0)
        side_layout.addWidget(self.controls)
        side_layout.addWidget(self.deviations)
        side_layout.addWidget(fit_group)
        side_layout.addWidget(self.thermal_panel)  # shown with a temperature channel
        side_layout.addWidget(self.array_panel)
        side_layout.addStretch(1)
        scroll = QScrollArea()
        scroll.setWidget(side)
        scroll.setWidgetResizable(True)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        scroll.setMinimumWidth(
            side.minimumSizeHint().width() + scroll.verticalScrollBar().sizeHint().width() + 4
        )
        splitter = QSplitter(Qt.Horizontal)
        splitter.addWidget(left)
        splitter.addWidget(scroll)
        splitter.setStretchFactor(0, 1)
        splitter.setSizes([880, 390])
        layout = QVBoxLayout(self)
        layout.addWidget(splitter)

    # ------------------------------------------------------------ public API
    @property
    def analysis(self):
        """The analysis drawn, or None: the workspace's (the gyros'), or the accelerometers' when the
        tab shows them (:meth:`showing_accelerometers`)."""
        return self.accelerometers.analysis if self.showing_accelerometers() else self.workspace.analysis

    def showing_accelerometers(self) -> bool:
        """Whether the tab analyses the recording's accelerometer axes (not its gyros)."""
        return self.state.settings.kind == ACCELEROMETER.name and bool(self.state.accelerometers)

    def analysed_recording(self):
        """The recording the analysis drawn is of: the recording, or with its accelerometer axes as
        its channels (``core.channel_kinds.channel_recording``) when the tab shows them."""
        if self.recording is None or not self.showing_accelerometers():
            return self.recording
        return channel_recording(self.recording, self.state.accelerometers, ACCELEROMETER)

    def set_recording(self, recording) -> None:
        """Open ``recording`` in the workspace (every view follows; this tab analyses it: ranges and
        fits start from the suggestions, or from the session given to :meth:`restore_session`)."""
        self.workspace.set_recording(recording)

    def _open(self, recording) -> None:
        self._pending_live = None
        self.accelerometers.forget()
        self._kind_views = {}
        self.plot.clear()  # nothing of the previous recording stays on screen
        self.fit_panel.clear()
        self.controls.clear_marks()
        self._show(recording)
        state = self.state.take_restored()  # its settings reach the controls through the state
        self.fit_panel.restore_session(state)
        self.analyse()

    def session_state(self) -> dict:
        """The state's settings, the fit panel's mode and ranges and the deviation compared, JSON-ready
        (for a session)."""
        self._store_fit_view()
        return {**self.state.settings.to_session(), **self.fit_panel.session_state()}

    def restore_session(self, state: dict) -> None:
        """Apply a :meth:`session_state` to the next :meth:`set_recording`: the controls before its
        analysis, the fit mode and ranges when the analysis arrives (so the table shows the saved fits)."""
        self.workspace.allan.restored = state

    def show_comparison(self, shown: bool = True) -> None:
        """Show the comparison page (else this recording's)."""
        self.pages.setCurrentWidget(self.comparison if shown else self._plot_and_table)

    def showing_comparison(self) -> bool:
        """Whether the comparison page is in front (Export -> Report then covers every recording)."""
        return self.pages.currentWidget() is self.comparison

    def _page_changed(self, _index: int) -> None:
        self._status_box.setVisible(not self.showing_comparison())

    def reset_file_format(self) -> None:
        """Show the current recording's units and data type again (after a re-read that failed)."""
        if self.recording is not None:
            r = self.recording
            self.controls.show_file_format(r.units, r.data_type, r.path is not None)

    def follow_live(self, recording) -> None:
        """Slot for the growing recording of the Acquisition tab (call every few seconds).

        Ignored unless 'Follow live recording' is ticked. While an analysis runs, the newest
        recording waits and older waiting ones are dropped, so a long analysis is never starved.
        """
        if recording is None or not self.state.follow_live:
            return
        if self.runner.running or self.accelerometers.running:
            self._pending_live = recording
            return
        self._pending_live = None
        same = self.recording is not None and tuple(self.recording.names) == tuple(recording.names)
        if not same:  # another stream: its own rate, all of it, the board of its frame description
            self.state.set(rate_hz=float(recording.rate_hz), sample_range=None)
            source = self.workspace.live.source
            self.state.set_board(*board_of_format(None if source is None else source.format_name))
        self._show(recording)
        self.analyse(live=True)

    def analyse(self, live: bool = False) -> None:
        """Run the analysis the controls ask for on the current recording (superseding a running one).

        ``live``: the request comes from :meth:`follow_live`; its failures (a recording still too
        short, say) go to the status line instead of a dialog.
        """
        self._rerun.stop()
        if self.recording is None:
            return
        recording, request = self.recording, self.state.settings.request()
        self._started = time.perf_counter()
        self.status.setText(f"Analysing {recording.samples} samples...")
        self.state.requested = True
        self._store_fit_view()
        if self.showing_accelerometers():
            self.accelerometers.request(recording, request, self.state.accelerometers)
        else:
            self.runner.request(recording, request, live=live)

    def cancel(self) -> None:
        """Stop the running analysis (the plot keeps the previous one)."""
        self._pending_live = None
        self.runner.cancel()

    def export(self) -> None:
        """Ask for a file and export coefficients (CSV, JSON, Kalibr YAML) or the plot (PNG, SVG)."""
        if self.analysis is None:
            self.error.emit("nothing to export yet: open a recording and let the analysis finish")
            return
        path, chosen = QFileDialog.getSaveFileName(
            self, "Export Allan results", str(default_export_path(self.recording)), ";;".join(EXPORT_FILTERS)
        )
        if path:
            if not Path(path).suffix:
                path += EXPORT_FILTERS.get(chosen, ".csv")
            self.export_to(path)

    def export_to(self, path: str | Path) -> None:
        """Export to ``path`` by its suffix (the curves and the Kalibr file in a worker); ``exported``
        says when it is written, a failure goes to the ``error`` signal."""
        try:
            done = export_file(path, self)
        except OSError as exc:
            self.error.emit(f"{path}: cannot write: {exc.strerror or exc}")
            return
        except DataError as exc:
            self.error.emit(str(exc))
            return
        if done is None:
            self.status.setText("Export cancelled")
        elif done == PENDING:
            self.status.setText(f"Analysing the accelerometers for {path}: its dialog opens when done…")
        elif callable(done):
            self.status.setText(f"Exporting {path}…")
            self._exports.submit(lambda progress: (path, _written(path, done, progress)))
        else:
            self._exported(path, done)

    def _exported(self, path: str | Path, notes: tuple[str, ...]) -> None:
        remember_export_folder(path)
        self.status.setText(" ".join([f"Exported {path}.", *notes]))
        self.exported.emit(str(path))

    def coefficient_export(self) -> CoefficientExport:
        """The coefficients shown, with what was analysed (for the export files)."""
        a, panel = self.analysis, self.fit_panel
        ranges = {
            name: {
                t: (r.tau_min, r.tau_max)
                for t in terms.to_dict()
                if (r := panel.tau_range(t, name)) and r.enabled
            }
            for name, terms in panel.payload()
        }
        source = None if self.recording is None or self.recording.path is None else str(self.recording.path)
        request = self.state.settings.request()
        settings = {**a.settings.to_dict(), "t_start_s": request.t_start, "t_stop_s": request.t_stop}
        export = CoefficientExport(
            panel.payload(),
            panel.mode,
            a.rate_hz,
            a.samples,
            source,
            ranges,
            settings,
            a.notes,
            flags=panel.fit_flags(),
        )
        if self.showing_accelerometers():  # the rows in IEEE Std 1293 names and units
            return replace(export, gyros=(), accels=export.gyros)
        return export

    def shutdown(self) -> None:
        """Stop the timers and wait for the workers (the main window calls this when it closes)."""
        self._rerun.stop()
        self._pending_live = None
        self.runner.shutdown()
        self.accelerometers.shutdown()
        self._exports.shutdown()
        self.deviations.shutdown()
        self.array_panel.shutdown()
        self.fit_panel.shutdown()
        self.comparison.shutdown()

    # ------------------------------------------------------------- internals
    def _show(self, recording) -> None:
        self.recording = recording
        channels = max(recording.n_gyros, len(self.state.accelerometers))
        self.controls.set_recording(recording, gyro_colours(channels))
        self.unit_offer.show_for(recording)

    def _fit_table_box(self) -> None:
        """The table's box no taller than its rows (a few gyros leave no gap) and, at first, than
        :data:`TABLE_SHARE` of the plot's and table's height (24 channels' rows scroll rather than
        squeeze the plot); the plot takes the rest when the rows changed (a height the user dragged
        stays otherwise)."""
        rows = self.fit_panel.table.maximumHeight()
        if rows != self._table_box.maximumHeight():
            self._table_box.setMaximumHeight(rows)
            total = self._plot_and_table.height()
            shown = max(TABLE_MIN_HEIGHT, min(rows, int(TABLE_SHARE * total)))
            self._plot_and_table.setSizes([total - shown, shown])

    def _follow_toggled(self, on: bool) -> None:
        """Follow the workspace's live recording (at once, when one is streaming)."""
        self.state.follow_live = on
        if on:
            self.follow_live(self.workspace.live.recording)

    def _schedule(self) -> None:
        if self.recording is not None:
            self._rerun.start()

    def _running_changed(self, running: bool) -> None:
        self.progress.setVisible(running)
        self.cancel_button.setVisible(running)
        if running:
            self.progress.setValue(0)

    def _analysis_done(self, analysis) -> None:
        """The workspace's (gyro) analysis arrived: drawn unless the tab shows accelerometers."""
        if not self.showing_accelerometers():
            self._draw(analysis)

    def _accelerometers_done(self, analysis) -> None:
        if self.showing_accelerometers():
            self._draw(analysis)

    def _draw(self, analysis) -> None:
        names = [g.name for g in analysis.gyros]
        for name in self.plot.curve_names():
            if name not in names:
                self.plot.remove_curve(name)
        for g, color in zip(analysis.gyros, gyro_colours(len(names))):
            self.plot.add_curve(g.name, g.allan, color, band=True)
        self._rebuild_show_boxes(names)
        for name, box in self._show_boxes.items():
            self.plot.set_curve_visible(name, box.isChecked())
        self.fit_panel.set_analysis(analysis, ACCELEROMETER if self.showing_accelerometers() else GYRO)
        self._fit_table_box()
        self.controls.show_spikes(analysis.quality)
        self.controls.show_motion(analysis.quality)
        seconds = time.perf_counter() - self._started
        duration = analysis.samples / analysis.rate_hz
        summary = (
            f"{analysis.samples} samples at {analysis.rate_hz:g} Hz ({duration:g} s) analysed in "
            f"{seconds:.1f} s. Bands: 68 % confidence."
        )
        marks = [self.state.markers_note] if self.state.markers_note else []
        self.status.setText("\n".join([summary, *analysis.notes, *marks]))  # a note a line
        self.analysis_ready.emit(analysis)
        self._next_live()

    def _analysis_failed(self, message: str, live: bool) -> None:
        if live:
            self.status.setText(f"Live analysis: {message}")
        else:
            self.status.setText(message)
            self.error.emit(message)
        self._next_live()

    def _analysis_cancelled(self) -> None:
        self.status.setText(
            "Analysis cancelled" + ("; the plot shows the previous one" if self.analysis else "")
        )
        self._next_live()

    def _next_live(self) -> None:
        pending, self._pending_live = self._pending_live, None
        if pending is not None:
            self.follow_live(pending)

    def _rebuild_show_boxes(self, names: list[str]) -> None:
        if list(self._show_boxes) == names:
            return
        for box in self._show_boxes.values():
            self.show_row.removeWidget(box)
            box.deleteLater()
        self._show_boxes = {}
        for name, color in zip(names, gyro_colours(len(names))):
            box = QCheckBox(name, checked=True)
            box.setStyleSheet(f"QCheckBox {{ color: {color}; font-weight: bold; }}")
            box.toggled.connect(lambda on, n=name: self.plot.set_curve_visible(n, on))
            self.show_row.insertWidget(self.show_row.count() - 1, box)  # before the stretch
            self._show_boxes[name] = box

    def _publish_terms(self, payload) -> None:
        """The table's coefficients changed: hand them to the workspace as a TermSet (with the joint
        fit's N, K or Q where a slope fit gives none) and to the ``noise_terms_changed`` signal; an
        accelerometer analysis' are never published (they are not gyro terms)."""
        if self.showing_accelerometers():
            self.store_state()
            return
        if self.analysis is not None and self.recording is not None:
            mode = self.fit_panel.mode
            detail = self.workspace.request.describe(self.recording.rate_hz)
            shown = dict(payload)
            self.workspace.set_noise_terms(term_set_from(self.analysis, mode, shown, self.recording, detail))
        self.store_state()
        self.noise_terms_changed.emit(payload)

    def store_state(self) -> None:
        """Keep the fit view shown in the workspace's state (for a session)."""
        self._store_fit_view()

    def _store_fit_view(self) -> None:
        panel = self.fit_panel
        self.state.set_fit_view(panel.mode, panel.active_gyro or None, panel.ranges)

    # ------------------------------------------------------- sensor kinds
    def _wire_kinds(self) -> None:
        """The accelerometers' own analysis runner and the kind switch (module docstring)."""
        self.accelerometers = ChannelAnalysis(self.workspace, self)
        self.accelerometers.progress.connect(lambda f: self.progress.setValue(int(1000 * f)))
        self.accelerometers.failed.connect(lambda message: self._analysis_failed(message, False))
        self.accelerometers.cancelled.connect(self._analysis_cancelled)
        self.accelerometers.running_changed.connect(self._running_changed)
        self.accelerometers.finished.connect(self._accelerometers_done)
        self._kind_views: dict[str, dict] = {}  # each kind's fit view, kept across a switch
        self.state.terms_publisher = not self.showing_accelerometers()
        self.controls.kind_changed.connect(self._kind_changed)

    def _kind_changed(self, kind: str) -> None:
        """Show the other kind: its fit view back, the plot cleared until its analysis is drawn."""
        old = GYRO.name if kind == ACCELEROMETER.name else ACCELEROMETER.name
        self.state.terms_publisher = not self.showing_accelerometers()
        self.fit_group.setTitle(_FIT_TITLE[kind])
        if self.recording is None or self.recording is not self.workspace.recording:
            return  # a new recording opening: it analyses itself
        if self.fit_panel.ranges:
            self._kind_views[old] = self.fit_panel.session_state()
        self.plot.clear()
        self.fit_panel.clear()
        self.controls.clear_marks()
        self.fit_panel.restore_session(self._kind_views.get(kind))
        self.analyse()


#: the fit panel's title per sensor kind
_FIT_TITLE = {GYRO.name: "Noise terms (IEEE Std 952)", ACCELEROMETER.name: "Noise terms (IEEE Std 1293)"}


def _written(path, job, progress) -> tuple[str, ...]:
    """Run an export ``job`` (in a worker); a file that cannot be written is a DataError naming it."""
    try:
        return job(progress)
    except OSError as exc:
        raise DataError(f"{path}: cannot write: {exc.strerror or exc}") from None
