"""The main window: the Acquisition, Allan and Fusion tabs, menus, status bar and settings.

The window owns the :class:`~vgyro_gui.workspace.model.Workspace` the tabs are views of, and the
one :class:`~vgyro_gui.gui.analysis_service.AnalysisService` that analyses its recording. Opening a
file reads it in a worker (progress and Cancel in the status bar), then puts it in the workspace.

The status bar shows the state (the recording open, the source streaming: :meth:`MainWindow.state_text`);
a message about something that happened (an error, a cancel) stays :data:`EVENT_MESSAGE_MS`, then
the state comes back. Closing during a job returns at once: every job is cancelled, none waited for
(:func:`~vgyro_gui.gui.workers.close_all`; stderr says how many were stopped), the window hides,
then the threads it started stop (a recording's file is closed complete).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from PySide6.QtCore import QSettings, Qt, QTimer
from PySide6.QtGui import QAction, QCloseEvent, QDragEnterEvent, QDropEvent, QIcon, QKeySequence
from PySide6.QtWidgets import (
    QDialog,
    QFileDialog,
    QFrame,
    QMainWindow,
    QMessageBox,
    QProgressBar,
    QPushButton,
    QScrollArea,
    QTabWidget,
    QWidget,
)

from vgyro_gui import assets
from vgyro_gui.core.recording import Recording
from vgyro_gui.gui.about import about_text
from vgyro_gui.gui.acquisition.tab import AcquisitionTab
from vgyro_gui.gui.allan.tab import AllanTab
from vgyro_gui.gui.analysis_service import AnalysisService, read_recording
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.gui.help import shortcuts_dialog, user_guide_dialog
from vgyro_gui.gui.read_error import SKIP_TEXT, SKIP_TIP, offers_skip
from vgyro_gui.gui.session_io import SessionController, is_session
from vgyro_gui.gui.topic_dialog import CANCELLED, ask_topic
from vgyro_gui.gui.workers import TaskRunner, close_all
from vgyro_gui.workspace.model import Workspace

TAB_TITLES = {"acquisition": "Acquisition", "allan": "Allan", "fusion": "Fusion"}
RECORDING_FILTER = (
    "Recordings and sessions (*.csv *.tsv *.txt *.npz *.vgyro);;ROS bags (*.bag *.mcap *.db3);;All files (*)"
)
MAX_RECENT = 8
#: the smallest window (pixels): a 1024 x 700 screen holds it; the tabs scroll inside when they need more
MINIMUM_SIZE = (800, 560)
#: a message about something that happened (an error, a cancel) stays this long, ms, then the
#: status bar shows the state again (what is open, what streams)
EVENT_MESSAGE_MS = 8000
READY_TEXT = "Ready: open a recording (Ctrl+O) or connect a source"


class _TabHolder(QWidget):
    """Holds one tab at its own size, down to the tab's minimum size, without the tab's height-for-width
    (word-wrapped labels): a scroll area asks a layout for its height at the width given and scrolled
    tabs that fit."""

    def __init__(self, tab: QWidget) -> None:
        super().__init__()
        self.tab = tab
        tab.setParent(self)

    def minimumSizeHint(self):  # noqa: N802 - Qt API
        return self.tab.minimumSizeHint()

    def sizeHint(self):  # noqa: N802 - Qt API
        return self.tab.sizeHint()

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt API
        self.tab.setGeometry(self.rect())


def _scrolled(tab: QWidget) -> QScrollArea:
    """``tab`` in a frameless scroll area: on a screen smaller than the tab's minimum (1024 x 700) it
    scrolls instead of widening the window past the screen or cutting its widgets."""
    area = QScrollArea()
    area.setWidget(_TabHolder(tab))
    area.setWidgetResizable(True)
    area.setFrameShape(QFrame.NoFrame)
    return area


class MainWindow(QMainWindow):
    """The application window. Tabs hold no analysis state of their own beyond what they draw."""

    def __init__(self) -> None:
        super().__init__()
        self.setWindowTitle("vgyro")
        self.setWindowIcon(QIcon(str(assets.resource_path(assets.ICON_SVG))))
        self.setAcceptDrops(True)
        self.settings = QSettings()
        self.error_dialog: QMessageBox | None = None
        self.guide_window: QDialog | None = None
        self.shortcuts_window: QDialog | None = None
        self.workspace = Workspace()
        self.analyses = AnalysisService(self.workspace, self)

        self.acquisition_tab = AcquisitionTab(self, self.workspace)
        self.allan_tab = AllanTab(self, self.workspace, self.analyses)
        self.fusion_tab = FusionTab(self, self.workspace, self.analyses)
        self.tabs = QTabWidget()
        self._tab_index = {
            "acquisition": self.tabs.addTab(_scrolled(self.acquisition_tab), TAB_TITLES["acquisition"]),
            "allan": self.tabs.addTab(_scrolled(self.allan_tab), TAB_TITLES["allan"]),
            "fusion": self.tabs.addTab(_scrolled(self.fusion_tab), TAB_TITLES["fusion"]),
        }
        self.setCentralWidget(self.tabs)
        self.setMinimumSize(*MINIMUM_SIZE)
        self.acquisition_tab.analyse_requested.connect(self.show_recording)
        self.acquisition_tab.analyse_requested.connect(
            lambda _r: self.tabs.setCurrentIndex(self._tab_index["allan"])
        )
        self.acquisition_tab.error.connect(self.show_error)
        self.allan_tab.error.connect(self.show_error)
        self.fusion_tab.error.connect(self.show_error)

        self._closed = False
        self._opening: str | None = None  # the recent file being read (dropped from the list if it fails)
        self._reading: tuple[str, bool, dict] | None = None  # the file being read: path, remember, how
        self._read_as: dict = {}  # how the open recording's file was read (a re-read keeps it)
        self._loader = TaskRunner(self)
        self._loader.finished.connect(self._file_read)
        self._loader.failed.connect(self._file_failed)
        self._loader.cancelled.connect(lambda: self.show_event("Reading cancelled"))
        self._build_busy_indicator()
        self.allan_tab.reinterpret_requested.connect(self.reinterpret_file)
        self.sessions = SessionController(self)
        self._build_menus()
        self._event_timer = QTimer(self)
        self._event_timer.setSingleShot(True)
        self._event_timer.timeout.connect(self.show_state)
        self.workspace.live.source_changed.connect(lambda source: self.show_state())
        self.show_state()
        self._restore_settings()

    @property
    def recording(self) -> Recording | None:
        """The workspace's open recording."""
        return self.workspace.recording

    def _build_busy_indicator(self) -> None:
        """A progress bar and Cancel in the status bar while a file is read or analysed."""
        self.busy = QProgressBar(minimum=0, maximum=1000, textVisible=False)
        self.busy.setMaximumWidth(180)
        self.busy_cancel = QPushButton("Cancel")
        self.busy_cancel.setToolTip("Stop reading or analysing the file (what is open stays open)")
        self.busy_cancel.clicked.connect(self.cancel_loading)
        for w in (self.busy, self.busy_cancel):
            self.statusBar().addPermanentWidget(w)
            w.hide()
        self._loader.running_changed.connect(self._show_busy)
        self.analyses.running_changed.connect(self._show_busy)
        self.analyses.progress.connect(lambda f: self.busy.setValue(int(1000 * f)))
        self._loader.progress.connect(lambda f: self.busy.setValue(int(1000 * f)))  # bytes read

    def _show_busy(self, running: bool) -> None:
        if not running and (self._loader.running or self.analyses.running):
            return
        if running:
            self.busy.setRange(0, 1000)
            self.busy.setValue(0)
        self.busy.setVisible(running)
        self.busy_cancel.setVisible(running)

    def cancel_loading(self) -> None:
        """Cancel the file being read and the analysis running (the open recording stays)."""
        self._loader.cancel()
        self.analyses.cancel()

    # ----------------------------------------------------------------- menus
    def _build_menus(self) -> None:
        file_menu = self.menuBar().addMenu("&File")
        self.open_action = self._action(file_menu, "&Open recording...", QKeySequence.Open, self.choose_file)
        self._action(
            file_menu, "&Add recording to comparison...", None, self.allan_tab.comparison.choose_files
        )
        self.recent_menu = file_menu.addMenu("Open &recent")
        self._action(file_menu, "Open &sample recording", None, self.open_sample)
        file_menu.addSeparator()
        self.open_session_action = self._action(
            file_menu, "Open s&ession...", None, self.sessions.choose_and_open
        )
        self.save_session_action = self._action(
            file_menu, "&Save session...", QKeySequence.Save, self.sessions.choose_and_save
        )
        file_menu.addSeparator()
        self._action(file_menu, "&Export...", "Ctrl+E", self.export_current)
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", QKeySequence.Quit, self.close)

        view_menu = self.menuBar().addMenu("&View")
        for number, key in enumerate(TAB_TITLES, start=1):
            self._action(view_menu, TAB_TITLES[key], f"Ctrl+{number}", lambda k=key: self.show_tab(k))

        analysis_menu = self.menuBar().addMenu("&Analysis")
        self.run_fusion_action = self._action(analysis_menu, "&Run VG1 + VG2", "Ctrl+R", self.run_fusion)

        help_menu = self.menuBar().addMenu("&Help")
        self._action(help_menu, "&User guide", QKeySequence.HelpContents, self.show_user_guide)
        self._action(help_menu, "&Keyboard shortcuts", None, self.show_shortcuts)
        help_menu.addSeparator()
        self._action(help_menu, "&About vgyro", None, self.show_about)
        self._refresh_recent_menu()

    def _action(self, menu, text, shortcut, slot) -> QAction:
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
        action.triggered.connect(slot)
        menu.addAction(action)
        return action

    # ------------------------------------------------------------ recordings
    def choose_file(self) -> None:
        """Ask for recordings and open them (:meth:`open_files`)."""
        folder = str(self.settings.value("last_folder", str(Path.home())))
        paths, _ = QFileDialog.getOpenFileNames(self, "Open recordings", folder, RECORDING_FILTER)
        if paths:
            self.open_files(paths)

    def open_files(self, paths: list[str]) -> None:
        """Open ``paths[0]``; with more, they replace the Allan tab's comparison set and its page shows
        (one file replaces the open recording, and the comparison stays)."""
        self.open_file(paths[0])
        if len(paths) > 1:
            self.workspace.comparison.clear()
            self.allan_tab.comparison.add_files(paths[1:])
            self.show_tab("allan")
            self.allan_tab.show_comparison()

    def open_sample(self) -> None:
        """Open the bundled sample recording (a few minutes at the paper's Table 1 levels)."""
        self.open_file(str(assets.resource_path(assets.SAMPLE_RECORDING)), remember=False)

    def open_file(
        self,
        path: str,
        remember: bool = True,
        *,
        units: str | None = None,
        data_type: str | None = None,
        topic: str | list[str] | None = None,
        skip_bad_rows: bool = False,
    ) -> None:
        """Load ``path`` in the background; the tabs get it when it is read, or a dialog says why not.

        A ``.vgyro`` session opens its recording with the tabs set as they were saved. ``units`` and
        ``data_type`` override what the file declares (as ``load_recording``'s). A ROS bag opens
        ``topic`` (the user is asked when it has several Imu topics and none is given).
        ``skip_bad_rows``: as ``load_recording``'s; a file refused on a bad row gets a dialog that
        offers it (:mod:`~vgyro_gui.gui.read_error`).
        """
        if remember:
            self.settings.setValue("last_folder", str(Path(path).resolve().parent))
            self._add_recent(path)
        self._opening = str(Path(path).resolve()) if remember else None
        if is_session(path):
            self.sessions.open(path)
            return
        topic = ask_topic(self, path) if topic is None else topic
        if topic is CANCELLED:
            return
        self._event_timer.stop()
        self.statusBar().showMessage(f"Reading {path} ...")  # until it is read, fails or is cancelled
        how = {"topic": topic, "units": units, "data_type": data_type, "skip_bad_rows": skip_bad_rows}
        self._reading = (path, remember, how)
        self._loader.submit(lambda progress: read_recording(path, progress, **how))

    def reinterpret_file(self, units: str, data_type: str) -> None:
        """Read the current recording's file again as ``data_type`` in ``units`` (the Allan tab's
        "File holds" selector); a DataError leaves the current recording in place."""
        if self.recording is None or self.recording.path is None:
            return
        skip = self._read_as.get("skip_bad_rows", False)  # its bad rows are skipped again
        self.open_file(
            str(self.recording.path), remember=False, units=units, data_type=data_type, skip_bad_rows=skip
        )

    def read_skipping_bad_rows(self) -> bool:
        """Whether the open recording's file was read with its bad rows skipped (a session keeps it)."""
        return bool(self._read_as.get("skip_bad_rows", False))

    def remember_reading(self, how: dict) -> None:
        """How the open recording's file was read (``open_file``'s keywords), for a re-read and the
        session: a session's recording read with its own ``how``."""
        self._read_as = dict(how)

    def _file_read(self, recording: Recording) -> None:
        self._opening = None
        self.show_recording(recording)
        self._read_as = self._reading[2] if self._reading is not None else {}

    def _file_failed(self, message: str) -> None:
        """A file that could not be read: the dialog says why (offering to skip its bad rows when it
        names one: :func:`~vgyro_gui.gui.read_error.offers_skip`), and it leaves the recent files."""
        if self._opening is not None:
            self.forget_recent(self._opening)
            self._opening = None
        path, remember, how = self._reading if self._reading is not None else ("", False, {})
        if path and not how["skip_bad_rows"] and offers_skip(path, message):
            retry = {**how, "skip_bad_rows": True}
            self.show_error(message, (SKIP_TEXT, SKIP_TIP, lambda: self.open_file(path, remember, **retry)))
        else:
            self.show_error(message)
        self.allan_tab.reset_file_format()

    def show_recording(self, recording: Recording) -> None:
        """Open a loaded recording in the workspace (the Allan and Fusion tabs follow); nothing once
        the window has shut down (a recording read while it closed)."""
        if self._closed:
            return
        self.workspace.set_recording(recording)
        self._read_as = {}  # a session's or a live recording: read as declared
        name = Path(recording.path).name if recording.path else "live recording"
        self.setWindowTitle(f"vgyro - {name}")
        self.show_state()

    def state_text(self) -> str:
        """What the status bar shows when nothing just happened: the recording open, the source
        streaming (or how to start)."""
        recording, source = self.recording, self.workspace.live.source
        parts = []
        if recording is not None:
            name = Path(recording.path).name if recording.path else "live recording"
            parts.append(
                f"{name}: {recording.samples} samples x {recording.n_gyros} gyros at {recording.rate_hz:g} Hz"
            )
        if source is not None:
            parts.append(f"live: {source.name} ({source.rate_hz:g} Hz)")
        return "  |  ".join(parts) or READY_TEXT

    def show_state(self) -> None:
        """The status bar shows the current state (:meth:`state_text`), replacing any older message."""
        self._event_timer.stop()
        self.statusBar().showMessage(self.state_text())

    def show_event(self, message: str) -> None:
        """``message`` about something that just happened, for :data:`EVENT_MESSAGE_MS`; then the
        state again (a message never outlives what it was about)."""
        self.statusBar().showMessage(message)
        self._event_timer.start(EVENT_MESSAGE_MS)  # read at each call (tests shorten it)

    def show_error(self, message: str, action: tuple[str, str, Callable[[], None]] | None = None) -> None:
        """Show a user-facing error as a dialog (non-blocking, so acquisition goes on); ``action``
        (text, tooltip, what it does) adds a button that does it and closes the dialog."""
        self.show_event(message)
        dialog = QMessageBox(QMessageBox.Critical, "vgyro", message, QMessageBox.Ok, self)
        if action is not None:
            text, tip, act = action
            button = dialog.addButton(text, QMessageBox.AcceptRole)
            button.setToolTip(tip)
            button.clicked.connect(act)
        dialog.setWindowModality(Qt.WindowModal)
        dialog.open()
        self.error_dialog = dialog

    def export_current(self) -> None:
        """Export from the tab in front (each tab offers what it shows)."""
        self.current_tab().export()

    # ---------------------------------------------------------- recent files
    def recent_files(self) -> list[str]:
        value = self.settings.value("recent_files", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in value or []]

    def _add_recent(self, path: str) -> None:
        path = str(Path(path).resolve())
        recent = [path, *[p for p in self.recent_files() if p != path]][:MAX_RECENT]
        self.settings.setValue("recent_files", recent)
        self._refresh_recent_menu()

    def forget_recent(self, path: str) -> None:
        """Drop ``path`` from the recent files (it failed to open)."""
        path = str(Path(path).resolve())
        self.settings.setValue("recent_files", [p for p in self.recent_files() if p != path])
        self._refresh_recent_menu()

    def _refresh_recent_menu(self) -> None:
        self.recent_menu.clear()
        recent = self.recent_files()
        for path in recent:
            action = self.recent_menu.addAction(path)
            action.triggered.connect(lambda checked=False, p=path: self.open_file(p))
        self.recent_menu.setEnabled(bool(recent))

    # ------------------------------------------------------------- tabs, dnd
    def current_tab(self) -> QWidget:
        """The tab in front (its widget, inside the scroll area that holds it)."""
        return self.tabs.currentWidget().widget().tab

    def show_tab(self, key: str) -> None:
        """Bring the tab named ``key`` (acquisition, allan, fusion) to the front."""
        self.tabs.setCurrentIndex(self._tab_index[key])

    def dragEnterEvent(self, event: QDragEnterEvent) -> None:  # noqa: N802 - Qt API
        if event.mimeData().hasUrls():
            event.acceptProposedAction()

    def dropEvent(self, event: QDropEvent) -> None:  # noqa: N802 - Qt API
        for url in event.mimeData().urls():
            if url.isLocalFile():
                self.open_file(url.toLocalFile())
                event.acceptProposedAction()
                return

    def run_fusion(self) -> None:
        """Analysis > Run VG1 + VG2 (Ctrl+R): bring the Fusion tab to the front and run it."""
        self.show_tab("fusion")
        self.fusion_tab.run()

    def show_user_guide(self) -> None:
        """Help > User guide (F1): the bundled guide in its own window (offline)."""
        if self.guide_window is None:
            self.guide_window = user_guide_dialog(self)
        self.guide_window.show()
        self.guide_window.raise_()

    def show_shortcuts(self) -> None:
        """Help > Keyboard shortcuts: every key, read off the menus."""
        self.shortcuts_window = shortcuts_dialog(self)
        self.shortcuts_window.show()

    def show_about(self) -> None:
        QMessageBox.about(self, "About vgyro", about_text())

    # -------------------------------------------------------------- start-up
    def apply_startup(
        self, file: str | None, port: str | None, demo: bool, tab: str | None, topic: list[str] | None = None
    ) -> None:
        """Apply the ``vgyro gui`` options once the window is shown."""
        if demo:
            self.acquisition_tab.connect_simulated()
            if not file:
                self.open_sample()
        if port:
            self.acquisition_tab.connect_port(port)
        if file:
            self.open_file(file, topic=topic)
        if tab:
            self.show_tab(tab)

    # ------------------------------------------------------ settings, close
    def _restore_settings(self) -> None:
        geometry = self.settings.value("geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        else:
            self.resize(1280, 800)

    def closeEvent(self, event: QCloseEvent) -> None:  # noqa: N802 - Qt API
        if self.acquisition_tab.is_recording and self.isVisible() and not self._confirm_stop_recording():
            event.ignore()
            return
        self.settings.setValue("geometry", self.saveGeometry())
        busy = close_all(self)  # every job cancelled at once; none is waited for
        if busy:
            message = f"Closing: {busy} computation(s) stopped, their results dropped"
            self.statusBar().showMessage(message)
            print(f"vgyro: {message}", file=sys.stderr)
        self.hide()
        self.shutdown()
        super().closeEvent(event)

    def _confirm_stop_recording(self) -> bool:
        """Ask before quitting stops a recording (the file is closed complete either way)."""
        answer = QMessageBox.question(
            self,
            "vgyro",
            "A recording is in progress. Stop it and quit? (What is recorded so far is kept.)",
            QMessageBox.Yes | QMessageBox.No,
            QMessageBox.No,
        )
        return answer == QMessageBox.Yes

    def shutdown(self) -> None:
        """Stop every thread the window started (acquisition, recording, computations); from then on
        nothing read or computed reaches the tabs."""
        self._closed = True
        self._loader.shutdown()
        self.analyses.shutdown()
        self.sessions.shutdown()
        for tab in (self.acquisition_tab, self.allan_tab, self.fusion_tab):
            tab.shutdown()
