"""Sessions in the main window: File > Save session... / Open session..., and ``vgyro gui FILE.vgyro``.

:class:`SessionController` collects what the tabs show into the document of
:mod:`vgyro_gui.io.session` (their settings through ``session_state()``, plus the coefficient table
and the last fusion run's metrics as a record of what was seen) and restores it: it reads the
session, loads its recording in a worker (read as it was: same units and data type), gives each
tab its saved state (``restore_session``) and then hands the recording to the window, so the fit
regions land where they were saved when the analysis arrives and the table shows the same fits.
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QObject, Signal
from PySide6.QtWidgets import QFileDialog

from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.errors import DataError
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.loader import Recording, load_recording
from vgyro_gui.io.results import fusion_to_json
from vgyro_gui.io.session import SESSION_SUFFIX, load_session, save_session

SESSION_FILTER = f"vgyro sessions (*{SESSION_SUFFIX});;All files (*)"


def is_session(path: str | Path) -> bool:
    """Whether ``path`` names a session file (by its extension)."""
    return Path(path).suffix.lower() == SESSION_SUFFIX


def coefficients_record(fit_panel) -> dict:
    """The coefficient table as shown: ``{gyro: {term: {value, sigma, upper_bound, unit, text}}}``."""
    return {
        name: {t: {**terms[t].to_dict(), "text": fit_panel.table.text(name, t)} for t in TERMS}
        for name, terms in fit_panel.payload()
    }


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
        """The session of what the window shows (the keys :func:`~vgyro_gui.io.session.save_session`
        takes). Raises DataError when there is nothing to save or a fusion parameter is unreadable."""
        w = self.window
        recording: Recording | None = w.recording
        if recording is None or recording.path is None:
            raise DataError("nothing to save yet: open a recording file first (a session names its file)")
        try:
            fusion = w.fusion_tab.session_state()
        except ValueError as exc:
            raise DataError(f"cannot save the session: Fusion parameters: {exc}") from None
        run = w.fusion_tab.last_run
        analysis = w.allan_tab.analysis
        results = {
            "allan": None
            if analysis is None
            else {
                "samples": analysis.samples,
                "rate_hz": analysis.rate_hz,
                "fit_mode": w.allan_tab.fit_panel.mode,
                "coefficients": coefficients_record(w.allan_tab.fit_panel),
            },
            "fusion": None if run is None else {k: v for k, v in fusion_to_json(run).items() if k != "allan"},
        }
        return {
            "recording": {
                "path": str(recording.path),
                "units": recording.units,
                "data_type": recording.data_type,
            },
            "allan": w.allan_tab.session_state(),
            "fusion": fusion,
            "results": results,
        }

    def save(self, path: str | Path) -> bool:
        """Save the session to ``path``; a failure goes to the window's error dialog (False)."""
        try:
            written = save_session(path, self.collect())
        except DataError as exc:
            self.window.show_error(str(exc))
            return False
        self.window.statusBar().showMessage(f"Session saved to {written}")
        return True

    # ------------------------------------------------------------ opening
    def open(self, path: str | Path) -> None:
        """Read the session at ``path`` and load its recording in the background; a broken session or
        a missing recording goes to the window's error dialog."""
        try:
            state = load_session(path)
        except DataError as exc:
            self.window.show_error(str(exc))
            return
        self._pending = (Path(path), state)
        source = state["recording"]["resolved_path"]
        units, data_type = state["recording"].get("units"), state["recording"].get("data_type")
        self.window.statusBar().showMessage(f"Session {Path(path).name}: reading {source} ...")
        self._loader.submit(lambda progress: load_recording(source, units=units, data_type=data_type))

    def shutdown(self) -> None:
        """Wait for a recording being read (the window calls this when it closes)."""
        self._pending = None
        self._loader.shutdown()

    def _recording_loaded(self, recording: Recording) -> None:
        if self._pending is None:
            return
        (path, state), self._pending = self._pending, None
        w = self.window
        w.allan_tab.restore_session(state["allan"])
        w.fusion_tab.restore_session(state["fusion"])
        w.show_recording(recording)
        w.setWindowTitle(f"vgyro - {path.name} ({Path(recording.path).name})")
        self.restored.emit(str(path))

    def _recording_failed(self, message: str) -> None:
        self._pending = None
        self.window.show_error(message)
