"""The Acquisition tab: connect a serial gyro array (or the simulated one), watch it live, record it.

Any number of gyros: the channel picker chooses which are drawn (one plot each up to a few, overlaid
beyond). A source with other channels (a frame description's accelerometers, temperatures,
magnetometers; ASCII columns acc*, temp*, mag*) offers a choice of what to plot: the gyros, or one
kind of the others in its units (their own ring buffer and history, :data:`PLOT_KINDS`). When
bytes arrive but no valid frame does, the status badge turns amber and the raw console shows what
the port delivers (and sends start commands).

Layout: the plots take what the window leaves; the status scrolls in the side column, with Record,
Mark and Analyse below it, always in view (24 gyros at 1024 x 600 too); the window scrolls the tab
below its minimum size. Connect drops the backlog a device had queued (counted apart, see
:meth:`~vgyro_gui.acquisition.serial_source.SerialSource.start`).

Threads: the reader (``SerialSource``), the simulated device and the recorder run on their own
threads (see :mod:`vgyro_gui.acquisition.live_session`), and a real port is read by a process of its
own (:mod:`vgyro_gui.acquisition.port_drain`: a busy or starved window costs no frame; its death is
said once through ``error``, and the bytes a full ring lost are shown beside Dropped); this tab only
reads the ring buffer from a ~30 Hz ``QTimer``, so a slow display can never cost recorded data.
Connecting starts the session on a thread of its own (:mod:`.session_starter`: that process takes
0.2-2 s to start), the badge saying "CONNECTING..." meanwhile: the Connect button returns at once
(:meth:`AcquisitionTab.begin_connect`), and :meth:`AcquisitionTab.connect_source` returns the outcome
with the window's events processed while it waits.

The stream goes to the other tabs through the workspace's
:class:`~vgyro_gui.workspace.live_state.LiveState`: the source (name, format, rate) on connect, the
new frames from each timer tick, the growing recording every few seconds, and the host-clock check
(a warning under the status when the clock disagrees with the rate, as ``vgyro record`` gives).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtGui import QKeySequence, QShortcut
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QFrame,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QScrollArea,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.acquisition.live_session import LiveHistory, LiveSession, SourceChoice, make_recorder
from vgyro_gui.acquisition.protocol import gyro_names
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError, DeviceError
from vgyro_gui.gui.acquisition.analysis_pacer import AnalysisPacer
from vgyro_gui.gui.acquisition.live_plots import LivePlots, visible_stats
from vgyro_gui.gui.acquisition.raw_console import RawConsole
from vgyro_gui.gui.acquisition.record_panel import RecordPanel
from vgyro_gui.gui.acquisition.session_starter import SessionStarter
from vgyro_gui.gui.acquisition.source_panel import SourcePanel
from vgyro_gui.gui.acquisition.status_panel import StatusPanel
from vgyro_gui.gui.widgets.channel_picker import ChannelPicker
from vgyro_gui.gui.widgets.palette import gyro_colour
from vgyro_gui.gui.widgets.scroll_row import scroll_row
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording
from vgyro_gui.workspace.live_state import LiveSource
from vgyro_gui.workspace.model import Workspace

#: the plots are redrawn this often, ms (~30 Hz)
REDRAW_INTERVAL_MS = 33
#: the numbers are refreshed every this many timer ticks (~2.5 Hz: as fast as they can be read; at
#: 5 Hz, 24 gyros' statistics cost 2.6 % of a core)
STATS_EVERY = 12
#: ``live_recording`` is emitted at most this often, s (and less often while the live analyses are
#: slow: :mod:`.analysis_pacer`)
LIVE_RECORDING_INTERVAL_S = 5.0
#: fewer frames than this are not worth a live recording (the Allan tab needs 100)
MIN_LIVE_SAMPLES = 100
#: time spans offered for the live view: label -> seconds
WINDOWS = {"10 s": 10.0, "60 s": 60.0, "5 min": 300.0, "15 min": 900.0, "1 h": 3600.0}
#: what the plots can show: kind -> (label in the choice, the channel names' prefix, axis units);
#: the other channels are a format's acc*, temp* and mag* columns (a frame description's aux),
#: converted by the format (acc m/s², temp °C, mag µT, as the recorder writes them)
PLOT_KINDS = {
    "gyro": ("Gyros", "", "deg/s"),
    "acc": ("Accelerometers", "acc", "m/s²"),
    "temp": ("Temperature", "temp", "°C"),
    "mag": ("Magnetometers", "mag", "µT"),
}
#: width of the status and recording column, px
SIDE_WIDTH_PX = 330
EXPORT_FILTER = "CSV (*.csv);;Tab-separated (*.tsv);;NumPy (*.npz)"


class AcquisitionTab(QWidget):
    """Live acquisition: source, three linked plots, live numbers, recording with event markers.

    Signals
    -------
    error(str)
        A message for the operator (port cannot be opened, disk full...); the main window shows
        a dialog. Acquisition goes on where it can, and nothing already recorded is lost.
    analyse_requested(object)
        A :class:`~vgyro_gui.core.recording.Recording` for the Allan and Fusion tabs ("Analyse this
        recording"): the file being or last recorded, else the ring buffer's frames.

    The workspace's ``live`` state gets, from the redraw timer, only the new frames
    (``push_frames``), and every ~5 s while streaming a ``Recording`` of the frames held in the ring
    buffer (its 360,000 frames: the last hour at 100 Hz; ``path`` None; not built when nothing follows
    it; copied in a worker, off the GUI thread).
    """

    error = Signal(str)
    analyse_requested = Signal(object)

    def __init__(self, parent: QWidget | None = None, workspace: Workspace | None = None) -> None:
        super().__init__(parent)
        self.workspace = workspace if workspace is not None else Workspace()
        self.live = self.workspace.live
        self.session: LiveSession | None = None
        self.history: LiveHistory | None = None
        self._armed = False  # Record pressed while disconnected: the recording starts on connect
        self._last_file: Path | None = None
        self._ticks = 0
        self._pacer = AnalysisPacer(LIVE_RECORDING_INTERVAL_S)  # when the live analyses get a recording
        self.workspace.analysis_changed.connect(lambda _analysis: self._pacer.analysed(time.monotonic()))
        self._markers = 0
        self._problem: str | None = None  # the reader's trouble last said (port_drain's child died...)
        self._loader = TaskRunner(self)
        self._loader.finished.connect(self.analyse_requested)
        self._loader.failed.connect(self.error)
        # the ring copied for the live analyses in a worker: at 1 kHz x 24 the 6-minute ring is 78 MB,
        # 40-300 ms of copy (fresh pages) and gap search that stopped the plots every hand-over
        self._snapshots = TaskRunner(self)
        self._snapshots.finished.connect(self._hand_over)
        self._snapshots.failed.connect(self.error)
        self._starter = SessionStarter(self)
        self._starter.done.connect(self._connect_done)

        self.source_panel = SourcePanel()
        self.source_panel.connect_clicked.connect(self._connect_clicked)
        self.source_panel.disconnect_clicked.connect(self.disconnect_source)
        self.source_panel.error.connect(self.error)
        self.channel_picker = ChannelPicker("Channels")
        self.channel_picker.setToolTip("Which gyros to draw: one plot each up to 4, overlaid beyond")
        self.raw_console = RawConsole()
        self.raw_console.setVisible(False)
        self.raw_console.send_requested.connect(self.send_to_device)
        self.raw_console.error.connect(self.error)
        self.console_button = QPushButton("Raw console")
        self.console_button.setCheckable(True)
        self.console_button.setToolTip("The bytes the port delivers (hex and text), and a line to send")
        self.console_button.toggled.connect(self._console_toggled)
        self.plots = LivePlots()
        self.plots.following_changed.connect(lambda following: self.follow_button.setEnabled(not following))
        self.channel_picker.selection_changed.connect(self.plots.set_selected)
        self.status_panel = StatusPanel()
        self.clock_warning = QLabel("")
        self.clock_warning.setWordWrap(True)
        self.clock_warning.setStyleSheet("color: #b00020;")
        self.clock_warning.setVisible(False)
        self.live.clock_changed.connect(self._show_clock_warning)
        self._set_channels(self.plots.names)
        self.record_panel = RecordPanel()
        self.record_panel.record_clicked.connect(self._record_clicked)
        self.record_panel.mark_clicked.connect(self.add_marker)

        self.kind_box = QComboBox()
        self.kind_box.setToolTip("What to plot: the gyros, or the device's other channels")
        self.kind_box.setVisible(False)  # shown when the format has other channels
        self.kind_box.activated.connect(lambda index: self.show_kind(self.kind_box.itemData(index)))
        self.aux_history: LiveHistory | None = None
        self.kind = "gyro"
        self.window_box = QComboBox()
        self.window_box.addItems(list(WINDOWS))
        self.window_box.setCurrentText("60 s")
        self.window_box.currentTextChanged.connect(lambda text: self.plots.set_window(WINDOWS[text]))
        self.follow_button = QPushButton("Follow live")
        self.follow_button.setToolTip("Back to the newest data after zooming or panning with the mouse")
        self.follow_button.setEnabled(False)
        self.follow_button.clicked.connect(self.plots.follow)
        self.freeze_button = QPushButton("Freeze view")
        self.freeze_button.setCheckable(True)
        self.freeze_button.setToolTip("Stop redrawing (acquisition and recording go on)")
        self.freeze_button.toggled.connect(self._freeze_toggled)
        self.clear_button = QPushButton("Clear view")
        self.clear_button.setToolTip("Forget the frames drawn (the recording and the buffer keep them)")
        self.clear_button.clicked.connect(self.clear_view)
        self.analyse_button = QPushButton("Analyse this recording")
        self.analyse_button.setToolTip(
            "Hand the data to the Allan and Fusion tabs: the file being (or last) recorded, "
            "else the last hour held in memory"
        )
        self.analyse_button.clicked.connect(self.analyse)

        self.plots.setToolTip("Mouse wheel: zoom; drag: pan (Follow live comes back)")
        view_bar = QHBoxLayout()
        view_bar.addWidget(QLabel("Show last"))
        view_bar.addWidget(self.window_box)
        view_buttons = (self.follow_button, self.freeze_button, self.clear_button, self.kind_box)
        for button in (*view_buttons, self.channel_picker):
            view_bar.addWidget(button)
        view_bar.addWidget(self.console_button)
        view_bar.addStretch(1)
        left = QVBoxLayout()
        left.addWidget(scroll_row(view_bar))  # a narrow window scrolls the bar, never widens the tab
        left.addWidget(self.plots, 3)
        left.addWidget(self.raw_console, 2)
        side = QWidget()
        side_layout = QVBoxLayout(side)
        side_layout.setContentsMargins(0, 0, 4, 0)
        side_layout.addWidget(self.status_panel)
        side_layout.addWidget(self.clock_warning)
        side_layout.addStretch(1)
        # the status scrolls on a short screen (24 gyros' statistics, a 600-px window), never cut;
        # Record, Mark and Analyse stay below it, always in view
        side_scroll = QScrollArea()
        side_scroll.setWidget(side)
        side_scroll.setWidgetResizable(True)
        side_scroll.setFrameShape(QFrame.NoFrame)
        side_scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        side.setFixedWidth(SIDE_WIDTH_PX)
        self.side_scroll = side_scroll
        side_column = QWidget()
        column = QVBoxLayout(side_column)
        column.setContentsMargins(0, 0, 0, 0)
        column.addWidget(side_scroll, 1)
        column.addWidget(self.record_panel)
        column.addWidget(self.analyse_button)
        side_column.setFixedWidth(SIDE_WIDTH_PX + side_scroll.verticalScrollBar().sizeHint().width())
        middle = QHBoxLayout()
        middle.addLayout(left, 1)
        middle.addWidget(side_column)
        # no scroll area of its own: the window scrolls the tab below its minimum size
        # (main_window._scrolled, without the word-wrapped labels' height-for-width, which made an
        # inner one taller than the window and put Record below its bottom at 1024 x 600)
        layout = QVBoxLayout(self)
        layout.addWidget(self.source_panel)
        layout.addLayout(middle, 1)

        for keys, context in (("M", Qt.WidgetWithChildrenShortcut), ("Ctrl+M", Qt.WindowShortcut)):
            shortcut = QShortcut(QKeySequence(keys), self, context=context)
            shortcut.activated.connect(self.add_marker)
        self.timer = QTimer(self)
        self.timer.setInterval(REDRAW_INTERVAL_MS)
        self.timer.timeout.connect(self._tick)

    # -- connecting ------------------------------------------------------------------------------

    def connect_simulated(self, *, ring: RingBuffer | None = None) -> bool:
        """Start the built-in simulated array on a pseudo-terminal and read it like a real port."""
        self.source_panel.select_port(None)
        return self._connect_panel_choice(ring)

    def connect_port(self, path: str, *, ring: RingBuffer | None = None) -> bool:
        """Connect to the serial port ``path`` with the settings shown; False (and ``error``) if it fails."""
        self.source_panel.select_port(path)
        return self._connect_panel_choice(ring)

    def connect_source(self, choice: SourceChoice, ring: RingBuffer | None = None) -> bool:
        """Connect to ``choice``, streaming into ``ring`` (a new one-hour buffer when None), and wait
        for the outcome with the window live (:meth:`begin_connect`: it repaints and answers meanwhile).

        Returns False, and emits ``error``, when the port cannot be opened.
        """
        self.begin_connect(choice, ring)
        self._starter.wait()
        return self.session is not None

    def begin_connect(self, choice: SourceChoice, ring: RingBuffer | None = None) -> None:
        """Start connecting to ``choice`` and return at once: the reader (a real port's process of its
        own: 0.2-2 s to start) starts on a thread of its own (:mod:`.session_starter`), the badge says
        "CONNECTING..." and Connect waits; then streaming as :meth:`connect_source` says, or ``error``.
        Nothing while a connect is under way."""
        if self._starter.busy:
            return
        self.disconnect_source()
        recorder = None
        if self._armed:
            recorder = self._new_recorder(choice, choice.port or "simulated array")
            if recorder is None:
                self._armed = False
                self.record_panel.set_recording(False)
        try:
            session = LiveSession(choice, ring, drop_backlog=True)  # a backlog is not a live frame
        except DataError as exc:  # a bad description
            self._connect_failed(recorder, exc)
            return
        self.status_panel.set_state("connecting", choice.port or "simulated array")
        self.source_panel.set_connecting(True)
        self.record_panel.setEnabled(False)  # Record arms the next connect: not this one, half made
        self._starter.start(session, recorder)

    def _connect_done(self, session: LiveSession, recorder, failure: BaseException | None) -> None:
        """The start of ``session`` returned (GUI thread): stream, or say why not."""
        self.source_panel.set_connecting(False)
        self.record_panel.setEnabled(True)
        if failure is not None:
            expected = isinstance(failure, DeviceError | DataError)
            if not expected:
                session.stop()  # what it had started before the bug
            self._connect_failed(recorder, failure if expected else None)
            if not expected:
                raise failure  # a bug: the window's crash report, as on the GUI thread
            return
        choice = session.choice
        self.session = session
        self._armed = False
        self.history = LiveHistory(session.ring.capacity, session.ring.n_channels)
        self.aux_history = None
        self.kind = "gyro"
        self._set_channels(gyro_names(session.fmt))
        self._fill_kinds(session.aux_names)
        self.raw_console.clear()
        self.plots.set_history(self.history, 1.0 / choice.rate_hz)
        self.plots.follow()
        self.freeze_button.setChecked(False)
        self.source_panel.set_connected(True)
        self.source_panel.save(choice)
        self.live.set_source(LiveSource(session.port, choice.format_name, choice.rate_hz))
        self.status_panel.set_state("connected", session.port)
        self._markers = 0
        self._problem = None
        self._pacer.reset(time.monotonic())
        if recorder is not None:
            self._last_file = recorder.path
            self.record_panel.set_recording(True, recorder.path)
        else:
            self._last_file = None
        self.timer.start()

    def _connect_failed(self, recorder, exc: DeviceError | DataError | None) -> None:
        """A port that will not open, a bad description (``exc``: said once; None: a bug, raised by
        the caller): nothing left running or on disk."""
        if recorder is not None:
            _discard(recorder)
        self._armed = False
        self.record_panel.set_recording(False)
        self.status_panel.set_state("disconnected")
        if exc is not None:
            self.error.emit(str(exc))

    def disconnect_source(self) -> None:
        """Stop reading (and recording: the file is closed complete); the data drawn stays."""
        session, self.session = self.session, None
        if session is None:
            return
        self.timer.stop()
        session.stop()
        self.live.set_source(None)
        if self.history is not None:
            self.history.pull(session.ring)
            if self.aux_history is not None and session.aux_ring is not None:
                self.aux_history.pull(session.aux_ring)
            self.plots.refresh()
        self._close_recorder(session)
        self.source_panel.set_connected(False)
        self.status_panel.set_diagnosis(None)
        self.status_panel.set_state("disconnected", f"last: {session.port}")
        self.status_panel.set_counters(session.stats())

    def _show_clock_warning(self, warning: str | None) -> None:
        self.clock_warning.setText(f"⚠ {warning}" if warning else "")
        self.clock_warning.setVisible(bool(warning))

    def _set_channels(self, names: tuple[str, ...] | list[str]) -> None:
        """Plots, picker and statistics for gyros called ``names`` (all drawn, the picker shows them)."""
        names = list(names)
        if names != self.plots.names or not self.channel_picker.names:
            self.plots.set_channels(names)
            self.channel_picker.set_names(names, colours=gyro_colour)
            self.status_panel.set_channels(names)

    def _fill_kinds(self, aux_names: tuple[str, ...]) -> None:
        """Offer the kinds of channel the source has (the choice hidden when it has gyros only)."""
        self.kind_box.clear()
        for kind, (label, prefix, _) in PLOT_KINDS.items():
            if kind == "gyro" or any(name.startswith(prefix) for name in aux_names):
                self.kind_box.addItem(label, kind)
        self.kind_box.setVisible(self.kind_box.count() > 1)

    def show_kind(self, kind: str) -> None:
        """Plot the gyros (``"gyro"``) or the source's other channels of ``kind`` ("acc", "temp",
        "mag"), in their units; the markers and the view stay, the statistics stay the gyros'."""
        session = self.session
        if kind not in PLOT_KINDS or session is None or self.history is None:
            return
        _, prefix, units = PLOT_KINDS[kind]
        if kind == "gyro":
            names, columns, history = list(gyro_names(session.fmt)), None, self.history
        else:
            columns = [i for i, name in enumerate(session.aux_names) if name.startswith(prefix)]
            if not columns or session.aux_ring is None:
                return
            if self.aux_history is None:  # made on first request: an hour of 24 channels is 150 MB
                self.aux_history = LiveHistory(session.aux_ring.capacity, session.aux_ring.n_channels)
                self.aux_history.pull(session.aux_ring)
            names, history = [session.aux_names[i] for i in columns], self.aux_history
        self.kind = kind
        self.kind_box.setCurrentIndex(max(0, self.kind_box.findData(kind)))
        markers = self.plots.markers
        self.plots.set_channels(names, columns=columns, units=units)
        self.channel_picker.set_names(names, colours=gyro_colour)
        self.plots.set_history(history, 1.0 / session.choice.rate_hz)
        for t, label in markers:
            self.plots.add_marker(t, label)
        self.plots.follow()

    def send_to_device(self, data: bytes) -> None:
        """Write ``data`` to the connected device (the raw console's Send); ``error`` if it cannot be."""
        source = self.session.source if self.session is not None else None
        try:
            if source is None:
                raise DeviceError("not connected: connect a source before sending to it")
            source.send(data)
        except DeviceError as exc:
            self.error.emit(str(exc))

    def _console_toggled(self, shown: bool) -> None:
        self.raw_console.setVisible(shown)
        if shown and self.session is not None and self.session.source is not None:
            self.raw_console.show_bytes(*self.session.source.raw_tail())

    def _panel_choice(self) -> SourceChoice | None:
        """The source panel's choice; None (and ``error``) when it does not make one."""
        try:
            return self.source_panel.choice()
        except DataError as exc:
            self.error.emit(str(exc))
            return None

    def _connect_panel_choice(self, ring: RingBuffer | None) -> bool:
        choice = self._panel_choice()
        return choice is not None and self.connect_source(choice, ring)

    def _connect_clicked(self) -> None:
        choice = self._panel_choice()
        if choice is not None:
            self.begin_connect(choice)  # the click returns at once: the window stays live while it connects

    # -- recording -------------------------------------------------------------------------------

    def start_recording(self, path: str | Path | None = None) -> bool:
        """Record to ``path`` (default: the panel's file); while disconnected, from the next connect."""
        if path is not None:
            self.record_panel.set_target(path)
        target = self.record_panel.target()
        if self.session is None:
            if self.record_panel.confirm_path(target) is None:
                return False
            self._armed = True
            self.record_panel.set_recording(True, target)
            self.record_panel.set_idle_text("Armed: recording starts with the first frame after Connect")
            return True
        if self.session.recorder is not None:
            return True
        recorder = self._new_recorder(self.session.choice, self.session.port)
        if recorder is None:
            return False
        self.session.attach(recorder)
        self._last_file = recorder.path
        self.record_panel.set_recording(True, recorder.path)
        return True

    @property
    def is_recording(self) -> bool:
        """True while frames are being written to a recording file."""
        return self.session is not None and self.session.recorder is not None

    def stop_recording(self) -> None:
        """Stop recording: the file and its sidecar are closed complete."""
        self._armed = False
        if self.session is not None:
            self._close_recorder(self.session)
        self.record_panel.set_recording(False)

    def _new_recorder(self, choice: SourceChoice, port: str):
        target = self.record_panel.target()
        replace = self.record_panel.confirm_path(target)
        if replace is None:
            return None
        try:
            return make_recorder(choice, target, force=replace, port=port)
        except DataError as exc:  # cannot create or write the file (disk full...)
            self.error.emit(str(exc))
        return None

    def _close_recorder(self, session: LiveSession) -> None:
        recorder = session.detach()
        if recorder is None:
            return
        self.record_panel.set_recording(False)
        self.record_panel.recording_finished()
        try:
            recorder.close()
        except DataError as exc:
            self.error.emit(f"{exc}. The frames recorded before it are kept; acquisition goes on.")
        self.record_panel.set_idle_text(f"Saved {recorder.frames:,} frames ({recorder.seconds:,.1f} s)")

    def _record_clicked(self, start: bool) -> None:
        if start:
            self.start_recording()
        else:
            self.stop_recording()

    def add_marker(self, label: str = "") -> None:
        """An operator event marker now: drawn on the plots, stored in the recording if one runs."""
        if self.session is None or self.history is None or len(self.history) == 0:
            return
        self._markers += 1
        label = label or f"M{self._markers}"
        self.plots.add_marker(float(self.history.t[-1]), label)
        if self.session.recorder is not None:
            self.session.recorder.mark(label)

    # -- view ---------------------------------------------------------------------------------------

    def clear_view(self) -> None:
        """Forget the frames drawn and the markers (the ring buffer and the recording keep theirs)."""
        for history in (self.history, self.aux_history):
            if history is not None:
                history.clear()
        self.plots.clear_markers()
        self.plots.refresh()

    def _freeze_toggled(self, frozen: bool) -> None:
        self.plots.set_frozen(frozen)
        self.freeze_button.setText("Unfreeze view" if frozen else "Freeze view")

    def _tick(self) -> None:
        session, history = self.session, self.history
        if session is None or history is None:
            return
        t, rates = history.pull(session.ring)
        self.live.push_frames(t, rates)
        if self.aux_history is not None and session.aux_ring is not None:
            self.aux_history.pull(session.aux_ring)
        if self.isVisible():
            self.plots.redraw()
        self._ticks += 1
        if self._ticks % STATS_EVERY == 0:
            self._update_numbers(session, history)
        now = time.monotonic()
        if (
            self.live.recording_changed.connected
            and len(session.ring) >= MIN_LIVE_SAMPLES
            and self._pacer.due(now)
        ):
            self._pacer.handed(now)
            self._snapshots.submit(lambda _progress: (session, session.recording_from_ring()))

    def _hand_over(self, snapshot: tuple[LiveSession, Recording | None]) -> None:
        """The ring's frames, copied in a worker, to the live analyses (unless their session is gone)."""
        session, recording = snapshot
        if session is self.session and recording is not None:
            self.live.set_recording(recording)

    def _update_numbers(self, session: LiveSession, history: LiveHistory) -> None:
        stats = session.stats()
        source = session.source
        if source is not None:
            if source.problem != self._problem:  # said once: the process reading the port died...
                self._problem = source.problem
                if source.problem:
                    self.error.emit(source.problem)
            self.status_panel.set_diagnosis(source.diagnosis(), session.port)
            if self.raw_console.isVisible():
                self.raw_console.show_bytes(*source.raw_tail())
        if stats is not None:
            self.status_panel.set_state(stats.state, session.port)
            self.status_panel.set_counters(stats)
        silence = time.monotonic() - float(history.host_t[-1]) if len(history) else None
        self.status_panel.set_silence(session.port, silence)
        self.live.check_clock(history.t, history.host_t)
        x0, x1 = self.plots.visible_range()
        stats_in_view = visible_stats(history, x0, x1)
        if len(history):  # the time the frames shown cover (the first window is not full yet)
            x0, x1 = max(x0, float(history.t[0])), min(x1, float(history.t[-1]))
        self.status_panel.set_gyro_stats(stats_in_view, max(0.0, x1 - x0))
        recorder = session.recorder
        if recorder is None:
            return
        if recorder.error is not None:
            self._close_recorder(session)
            return
        if self._ticks % (STATS_EVERY * 3) == 0 and stats is not None:  # about every second
            session.update_recorder_counters()
        try:
            size = os.path.getsize(recorder.path)
        except OSError:
            size = 0
        self.record_panel.set_progress(recorder.seconds, size, recorder.frames)

    # -- hand-over, export, shutdown ------------------------------------------------------------------

    def analyse(self) -> None:
        """Emit ``analyse_requested`` with the recording's file (read in the background) or the buffer."""
        if self._last_file is not None:
            path = self._last_file
            self._loader.submit(lambda progress: load_recording(path))
            return
        recording = self.session.recording_from_ring() if self.session is not None else None
        if recording is None:
            self.error.emit("nothing to analyse yet: connect a source and let some frames arrive")
            return
        self.analyse_requested.emit(recording)

    def export(self) -> None:
        """Save the frames held in memory (up to the last hour) to a file the operator chooses."""
        recording = self.session.recording_from_ring() if self.session is not None else None
        if recording is None:
            self.error.emit("nothing to export: connect a source and let some frames arrive")
            return
        path, _ = QFileDialog.getSaveFileName(self, "Export the buffered frames", "", EXPORT_FILTER)
        if not path:
            return
        try:
            write_recording(
                path, recording.t, recording.gyros, recording.names, rate_hz=recording.rate_hz,
                host_t=recording.host_t, seq=recording.seq,
            )  # fmt: skip
        except DataError as exc:
            self.error.emit(str(exc))

    def shutdown(self) -> None:
        """Stop every thread this tab started: recorder (file closed complete), reader, device, loader;
        a connect under way is waited for, then stopped."""
        self.timer.stop()
        pending = self._starter.take_over()
        if pending is not None:
            session, recorder, failure = pending
            if failure is None:
                session.stop()
                self._close_recorder(session)
            elif recorder is not None:
                _discard(recorder)
        self.disconnect_source()
        self._loader.shutdown()
        self._snapshots.shutdown()


def _discard(recorder) -> None:
    """Close and delete a recording that never received a frame (its port would not open)."""
    try:
        recorder.close()
    except DataError:
        pass  # nothing was written: the files go anyway
    for path in (recorder.path, recorder.sidecar):
        Path(path).unlink(missing_ok=True)
