"""The Allan tab's comparison: other recordings overlaid on the open one, with their coefficients.

:class:`ComparisonPanel` is the tab's "Comparison" page: an
:class:`~vgyro_gui.gui.widgets.allan_plot.AllanPlot` of every recording's Allan deviations with
their 68.3 % bands (recording ``k`` in :func:`~vgyro_gui.core.palette.gyro_colour` ``k``, the open
recording first; gyro column ``j`` in the report's dash ``io.report_plot.DASHES[j]``), a legend of
its own under the plot (:mod:`.comparison_legend`), and the
:class:`~.comparison_table.ComparisonTable` of their coefficients in the tab's fit mode
(:func:`~.report_export.compared`).

The members are the workspace's :class:`~vgyro_gui.workspace.comparison.Comparison`: each file is
read and analysed in the panel's :class:`~vgyro_gui.gui.workers.TaskRunner`, one at a time, with
progress and Cancel (Cancel stops the file running and drops the ones waiting), with its own settings
(the tab's when it was added, at its own rate over its whole record; a session's as saved). The open
recording stays the workspace's one: the Fusion tab and the fit panel never see a member. A session's
members are read when its recording opens (``Comparison.restored``).
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QSizePolicy,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.palette import gyro_colour
from vgyro_gui.core.progress import scaled
from vgyro_gui.errors import DataError
from vgyro_gui.gui.allan.comparison_legend import ComparisonLegend, dash_of
from vgyro_gui.gui.allan.comparison_table import ComparisonTable
from vgyro_gui.gui.allan.report_export import compared, report_units, write_tab_report
from vgyro_gui.gui.analysis_service import analysis_job, read_recording
from vgyro_gui.gui.widgets.allan_plot import AllanPlot
from vgyro_gui.gui.widgets.shown_refresh import ShownRefresh
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.workspace.allan_state import AllanSettings
from vgyro_gui.workspace.comparison import settings_for

#: the curves' width, px (thinner than the tab's own: 24 curves share the plot)
CURVE_WIDTH = 1.6
#: the splitter's starting sizes are 2 : 1 (plot : table) in these units (Qt scales them to fit)
TABLE_SHARE_PARTS = 100
#: the share of a member's progress bar its reading takes (the analysis the rest)
READ_SHARE = 0.3
#: the add dialog's filter: the main window's (recordings and bags; a session there is not a recording)
RECORDING_FILTER = "Recordings (*.csv *.tsv *.txt *.npz);;ROS bags (*.bag *.mcap *.db3);;All files (*)"


def member_job(path: str, how: dict, settings: AllanSettings | None, template: AllanSettings):
    """The worker job of one member: read ``path`` (``how``: units, data_type, topic) and analyse it
    with ``settings`` (None: ``template`` at the recording's own rate); returns ``(path, recording,
    settings, analysis)``."""

    def run(progress):
        recording = read_recording(path, scaled(progress, 0.0, READ_SHARE), **how)
        chosen = settings or settings_for(recording, template)
        analysis = analysis_job(recording, chosen.request())(scaled(progress, READ_SHARE, 1.0))
        return path, recording, chosen, analysis

    return run


class ComparisonPanel(QWidget):
    """The comparison page of an ``AllanTab`` (see the module docstring).

    Signals
    -------
    error(str) : a message for the error dialog (a file that cannot be read or analysed).
    refreshed() : the plot and the table were redrawn.
    """

    error = Signal(str)
    refreshed = Signal()

    def __init__(self, tab) -> None:
        super().__init__(tab)
        self.tab = tab
        self.comparison = tab.workspace.comparison
        #: the members waiting: (path, how to read it, its settings or None, the tab's settings then)
        self._queue: deque[tuple[str, dict, AllanSettings | None, AllanSettings]] = deque()
        self._running: str | None = None
        self.runner = TaskRunner(self)
        self.runner.progress.connect(lambda f: self.progress.setValue(int(1000 * f)))
        self.runner.finished.connect(self._arrived)
        self.runner.failed.connect(self._failed)
        self.runner.cancelled.connect(self._cancelled)
        self.plot = AllanPlot(units=report_units(tab))
        self.plot.legend.hide()  # 24 entries over the curves: the legend is below (ComparisonLegend)
        self.legend = ComparisonLegend()
        self.table = ComparisonTable()
        self._build()
        self._redraw = ShownRefresh(self, self.refresh)  # a hidden page redraws when shown
        self.comparison.changed.connect(self._redraw)
        self.comparison.analysed.connect(self._redraw)
        tab.workspace.recording_changed.connect(self._opened)
        tab.workspace.analysis_changed.connect(self._redraw)
        tab.fit_panel.coefficients_changed.connect(self._redraw)  # a drag, a mode switch
        tab.controls.units_changed.connect(self._units_changed)

    def _build(self) -> None:
        self.add_button = QPushButton("Add recording…")
        self.add_button.setToolTip("Analyse more recordings beside this one (each with its own settings)")
        self.add_button.clicked.connect(self.choose_files)
        self.remove_button = QPushButton("Remove")
        self.remove_button.setToolTip("Take the recordings of the selected rows out of the comparison")
        self.remove_button.clicked.connect(self.remove_selected)
        self.bands = QCheckBox("Bands", checked=True)
        self.bands.setToolTip("Draw each curve's 68 % confidence band")
        self.bands.toggled.connect(lambda _on: self.refresh())
        self.report_button = QPushButton("Report…")
        self.report_button.setToolTip(
            "Save the characterisation report of every recording compared (HTML, A4)"
        )
        self.report_button.clicked.connect(self.choose_report)
        self.progress = QProgressBar(minimum=0, maximum=1000, textVisible=False)
        self.progress.setMaximumWidth(140)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop reading and analysing the recordings being added")
        self.cancel_button.clicked.connect(self.cancel)
        self.status = QLabel("Add recordings to compare them with the open one")
        self.status.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)
        self.status.setStyleSheet("color: #444444;")
        top = QHBoxLayout()
        for w in (self.add_button, self.remove_button, self.bands, self.report_button):
            top.addWidget(w)
        top.addWidget(self.status, 1)
        top.addWidget(self.progress)
        top.addWidget(self.cancel_button)
        self._show_running(False)
        upper = QWidget()
        upper_layout = QVBoxLayout(upper)
        upper_layout.setContentsMargins(0, 0, 0, 0)
        upper_layout.addWidget(self.plot, 1)
        upper_layout.addWidget(self.legend)
        split = QSplitter(Qt.Vertical)
        split.addWidget(upper)
        split.addWidget(self.table)
        split.setStretchFactor(0, 2)
        split.setStretchFactor(1, 1)
        split.setSizes([2 * TABLE_SHARE_PARTS, TABLE_SHARE_PARTS])  # the table a third of the height
        split.setChildrenCollapsible(False)
        self.table.setMinimumHeight(80)
        self.plot.setMinimumHeight(180)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(top)
        layout.addWidget(split, 1)

    # ------------------------------------------------------------ public API
    @property
    def running(self) -> bool:
        """Whether a member is being read or analysed, or waits to be."""
        return self._running is not None or bool(self._queue)

    def choose_files(self) -> None:
        """Ask for recordings and add them."""
        folder = str(Path(self.tab.recording.path).parent) if self._has_file() else str(Path.home())
        paths, _ = QFileDialog.getOpenFileNames(
            self, "Add recordings to the comparison", folder, RECORDING_FILTER
        )
        self.add_files(paths)

    def add_files(self, paths, how: dict | None = None) -> None:
        """Read and analyse each of ``paths`` (``how``: ``read_recording``'s units, data_type, topic)
        with the tab's settings now (at each one's own rate), one after the other; the open recording
        and members already in the set are passed over (the status says so)."""
        skipped = []
        for path in paths:
            if self._is_primary(path) or self.comparison.member(path) is not None or self._queued(path):
                skipped.append(Path(path).name)
            else:
                self._queue.append((str(path), dict(how or {}), None, self.tab.state.settings))
        if skipped:
            self.status.setText(f"Already compared: {', '.join(skipped)}")
        if self._queue:
            self.tab.show_comparison()  # its progress and Cancel are on this page
        self._next()

    def remove(self, paths) -> None:
        """Take ``paths`` out of the set (the open recording stays: open another to replace it)."""
        for path in paths:
            self.comparison.remove(path)

    def remove_selected(self) -> None:
        """Remove the recordings of the table's selected rows."""
        chosen = self.table.selected_sources()
        self.remove([s for s in chosen if not self._is_primary(s)])
        if any(self._is_primary(s) for s in chosen):
            self.status.setText("The open recording stays in the comparison (open another to replace it)")

    def cancel(self) -> None:
        """Stop the member being read or analysed; those waiting are dropped."""
        self._queue.clear()
        self.runner.cancel()

    def choose_report(self) -> None:
        """Ask for a file and write the report of every recording compared."""
        folder = Path(self.tab.recording.path).parent if self._has_file() else Path.home()
        path, _ = QFileDialog.getSaveFileName(
            self, "Save the comparison report", str(folder / "comparison_report.html"), "HTML (*.html)"
        )
        if path:
            self.write_report(path if Path(path).suffix else path + ".html")

    def write_report(self, path: str | Path) -> None:
        """Write the report of every recording compared to ``path`` (a failure to ``error``)."""
        try:
            notes = write_tab_report(self.tab, path, members=True)
        except DataError as exc:
            self.error.emit(str(exc))
            return
        self.status.setText(" ".join([f"Wrote {path}.", *notes]))

    def refresh(self) -> None:
        """Redraw the curves, the legend and the table from the open recording and the members."""
        items, views = compared(self.tab)
        curves = []  # (name, AllanResult, colour, dash): recording k in its colour, gyro j in its dash
        columns: dict[int, list[str]] = {}
        labels = [Path(item.source).name or item.source for item in items]
        for k, (item, label) in enumerate(zip(items, labels)):
            for j, g in enumerate(item.analysis.gyros):
                curves.append((f"{label}: {g.name}", g.allan, gyro_colour(k), dash_of(j)))
                columns.setdefault(j, []).append(g.name)
        if self.plot.curve_names() != [name for name, *_ in curves]:
            self.plot.clear()  # else each curve takes its new data in place (a live analysis: 24 of them)
        for name, allan, colour, dash in curves:
            self.plot.add_curve(
                name, allan, colour, band=self.bands.isChecked(), width=CURVE_WIDTH, dash=dash, symbols=False
            )
        gyros = [" / ".join(dict.fromkeys(names)) for _, names in sorted(columns.items())]
        self.legend.show_entries(labels, gyros)
        self.table.show_items(items, views, report_units(self.tab))
        failed = [m.label for m in self.comparison.members if m.problem]
        if not self.running:
            n = len(items)
            text = f"{n} recording{'s' if n != 1 else ''} compared ({self._mode_words()})"
            self.status.setText(text + (f"; not analysed: {', '.join(failed)}" if failed else ""))
        self.refreshed.emit()

    def shutdown(self) -> None:
        """Stop the worker (the tab calls this when it closes)."""
        self._queue.clear()
        self.runner.shutdown()

    # ------------------------------------------------------------- internals
    def _mode_words(self) -> str:
        return "slope fits" if self.tab.fit_panel.mode == "range" else "joint fit"

    def _has_file(self) -> bool:
        return self.tab.recording is not None and self.tab.recording.path is not None

    def _is_primary(self, path) -> bool:
        r = self.tab.recording
        return r is not None and r.path is not None and Path(r.path).resolve() == Path(path).resolve()

    def _queued(self, path) -> bool:
        key = Path(path).resolve()
        running = self._running is not None and Path(self._running).resolve() == key
        return running or any(Path(p).resolve() == key for p, *_ in self._queue)

    def _next(self) -> None:
        if self._running is not None or not self._queue:
            self._show_running(self._running is not None)
            return
        path, how, settings, template = self._queue.popleft()
        self._running = path
        waiting = f" ({len(self._queue)} more waiting)" if self._queue else ""
        self.status.setText(f"Reading and analysing {Path(path).name}{waiting}…")
        self._show_running(True)
        self.runner.submit(member_job(path, how, settings, template))

    def _arrived(self, result) -> None:
        path, recording, settings, analysis = result
        self._running = None
        if self._is_primary(path) or self.comparison.member(path) is not None:
            self._next()  # opened as the recording meanwhile, or added twice: nothing to add
            return
        try:
            member = self.comparison.add(path, recording, settings)
        except DataError as exc:
            self.error.emit(str(exc))
        else:
            self.comparison.set_analysis(member, analysis)
        self._next()
        if not self.running:
            self.refresh()

    def _failed(self, message: str) -> None:
        path, self._running = self._running, None
        name = Path(path).name if path else "a recording"
        self.error.emit(message if path and (path in message or name in message) else f"{path}: {message}")
        self._next()
        self.refresh()

    def _cancelled(self) -> None:
        self._running = None
        self._queue.clear()
        self._show_running(False)
        self.status.setText("Adding cancelled; the comparison keeps the recordings analysed")

    def _show_running(self, running: bool) -> None:
        self.progress.setVisible(running)
        self.cancel_button.setVisible(running)
        if running:
            self.progress.setValue(0)

    def _units_changed(self, _units: str) -> None:
        self.plot.set_units(report_units(self.tab))  # the gyros' unit while accelerometers are shown
        self.refresh()

    def _opened(self, recording) -> None:
        """A recording opened: a member of the same file leaves the set; a session's members are read."""
        if recording is not None and recording.path is not None:
            self.comparison.remove(str(recording.path))
        restored, self.comparison.restored = self.comparison.restored, None
        missing = []
        for m in restored or ():
            if m.get("resolved_path") is None:
                missing.append(m.get("problem") or m["path"])
                continue
            how = {k: m[k] for k in ("units", "data_type") if k in m}
            if "topics" in m:
                how["topic"] = m["topics"]
            settings = AllanSettings.from_session(m["allan"])
            self._queue.append((m["resolved_path"], how, settings, settings))
        self._next()
        if missing:
            self.error.emit("Comparison: " + "; ".join(missing))
