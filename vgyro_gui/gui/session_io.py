"""Sessions in the main window: File > Save session... / Open session..., and ``vgyro gui FILE.vgyro``.

:class:`SessionController` writes the window's workspace as the document of
:mod:`vgyro_gui.io.session` (:mod:`vgyro_gui.workspace.session`) and restores it: it reads the
session, loads its recording in a worker (read as it was: same units and data type, or the same
topics of a ROS bag), puts the saved
tab settings in the workspace and then opens the recording, so the fit regions land where they were
saved when the analysis arrives and the table shows the same fits.
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QObject, Signal
from PySide6.QtWidgets import QFileDialog

from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError
from vgyro_gui.gui.analysis_service import read_recording
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.session import SESSION_SUFFIX, load_session, save_session
from vgyro_gui.workspace.session import restore, session_document

SESSION_FILTER = f"vgyro sessions (*{SESSION_SUFFIX});;All files (*)"


def is_session(path: str | Path) -> bool:
    """Whether ``path`` names a session file (by its extension)."""
    return Path(path).suffix.lower() == SESSION_SUFFIX


class SessionController(QObject):
    """Saves and opens sessions for a main window (``window``: its tabs, ``recording``, ``show_error``).

    Signals
    -------
    restored(str) : a session's recording was handed to the tabs (the session's path); the analyses
        it starts are still running.
    """

    restored = Signal(str)

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self._pending: tuple[Path, dict] | None = None
        self._how: dict = {}  # how the session's recording is being read (open_file's keywords)
        self._loader = TaskRunner(self)
        self._loader.finished.connect(self._recording_loaded)
        self._loader.failed.connect(self._recording_failed)

    # ------------------------------------------------------------ actions
    def choose_and_save(self) -> None:
        """Ask where to save the session (``.vgyro`` is added when missing) and save it."""
        recording = self.window.recording
        folder = Path(str(self.window.settings.value("last_folder", str(Path.home()))))
        name = f"{Path(recording.path).stem if recording is not None and recording.path else 'session'}"
        path, _ = QFileDialog.getSaveFileName(
            self.window, "Save session", str(folder / f"{name}{SESSION_SUFFIX}"), SESSION_FILTER
        )
        if path:
            self.save(path if is_session(path) else path + SESSION_SUFFIX)

    def choose_and_open(self) -> None:
        """Ask for a session file and open it (through the window, so it joins the recent files)."""
        folder = str(self.window.settings.value("last_folder", str(Path.home())))
        path, _ = QFileDialog.getOpenFileName(self.window, "Open session", folder, SESSION_FILTER)
        if path:
            self.window.open_file(path)

    # ------------------------------------------------------------- saving
    def collect(self) -> dict:
        """The session of the window's workspace (:func:`~vgyro_gui.workspace.session.session_document`).
        Raises DataError when there is nothing to save or a fusion parameter is unreadable."""
        document = session_document(self.window.workspace)
        if self.window.read_skipping_bad_rows():  # opened with "Skip bad rows": opens so again
            document["recording"]["skip_bad_rows"] = True
        return document

    def save(self, path: str | Path) -> bool:
        """Save the session to ``path``; a failure goes to the window's error dialog (False)."""
        try:
            written = save_session(path, self.collect())
        except DataError as exc:
            self.window.show_error(str(exc))
            return False
        self.window.show_event(f"Session saved to {written}")  # an event: the state comes back
        return True

    # ------------------------------------------------------------ opening
    def open(self, path: str | Path) -> None:
        """Read the session at ``path`` and load its recording in the background; a broken session or
        a missing recording goes to the window's error dialog."""
        try:
            state = load_session(path)
        except DataError as exc:
            self.window.forget_recent(str(path))
            self.window.show_error(str(exc))
            return
        self._pending = (Path(path), state)
        read_as = state["recording"]
        source, topics = read_as["resolved_path"], read_as.get("topics")
        how = {
            "topic": topics,
            "units": read_as.get("units"),
            "data_type": read_as.get("data_type"),
            "skip_bad_rows": read_as.get("skip_bad_rows", False),
        }
        self.window.statusBar().showMessage(f"Session {Path(path).name}: reading {source} ...")
        self._how = how
        self._loader.submit(lambda progress: read_recording(source, progress, **how))

    def shutdown(self) -> None:
        """Wait for a recording being read (the window calls this when it closes)."""
        self._pending = None
        self._loader.shutdown()

    def _recording_loaded(self, recording: Recording) -> None:
        if self._pending is None:
            return
        (path, state), self._pending = self._pending, None
        w = self.window
        restore(w.workspace, state)
        w.show_recording(recording)
        w.remember_reading(self._how)  # a re-read in other units skips the bad rows again
        w.setWindowTitle(f"vgyro - {path.name} ({Path(recording.path).name})")
        self.restored.emit(str(path))

    def _recording_failed(self, message: str) -> None:
        if self._pending is not None:
            self.window.forget_recent(str(self._pending[0]))
        self._pending = None
        self.window.show_error(message)
