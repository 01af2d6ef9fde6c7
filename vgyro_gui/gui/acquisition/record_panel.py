"""The recording controls: the file to write, Record / Stop, duration and size, event markers.

The next file is a time-stamped name in the last folder used unless the operator chose one with
"Choose..." (whose dialog asks before replacing a file). An existing file is never replaced without
a question (:meth:`RecordPanel.confirm_path`).
"""

from __future__ import annotations

import time
from pathlib import Path

from PySide6.QtCore import QSettings, Qt, Signal
from PySide6.QtWidgets import (
    QFileDialog,
    QGridLayout,
    QGroupBox,
    QLabel,
    QLineEdit,
    QMessageBox,
    QPushButton,
    QWidget,
)

RECORD_FILTER = "CSV recordings (*.csv)"
FOLDER_KEY = "acquisition/record_folder"
RECORD_STYLE = "QPushButton { background: #c62828; color: white; font-weight: bold; padding: 6px; }"
STOP_STYLE = "QPushButton { background: #424242; color: white; font-weight: bold; padding: 6px; }"


class RecordPanel(QGroupBox):
    """File, Record / Stop, the running duration and size, and the marker button.

    Signals
    -------
    record_clicked(bool)
        True: start recording to :meth:`target`; False: stop.
    mark_clicked(str)
        An event marker with this label (may be empty: the tab numbers it).
    """

    record_clicked = Signal(bool)
    mark_clicked = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__("Recording", parent)
        self._chosen: Path | None = None
        self._replace_ok = False
        self._recording = False
        self.file_label = QLabel()
        self.file_label.setWordWrap(True)
        self.file_label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.choose_button = QPushButton("Choose file...")
        self.choose_button.clicked.connect(self.choose_file)
        self.record_button = QPushButton()
        self.record_button.setMinimumHeight(34)
        self.record_button.setToolTip(
            "Record to the file above; pressed before Connect, the recording starts with the first frame"
        )
        self.record_button.clicked.connect(lambda: self.record_clicked.emit(not self._recording))
        self.info_label = QLabel("Not recording")
        self.marker_edit = QLineEdit()
        self.marker_edit.setPlaceholderText("marker label (optional)")
        self.marker_edit.returnPressed.connect(self._mark)
        self.mark_button = QPushButton("Mark  (M)")
        self.mark_button.setToolTip("Add an event marker now (M or Ctrl+M); stored in the recording")
        self.mark_button.clicked.connect(self._mark)

        grid = QGridLayout(self)
        grid.addWidget(self.file_label, 0, 0, 1, 2)
        grid.addWidget(self.choose_button, 1, 0)
        grid.addWidget(self.record_button, 1, 1)
        grid.addWidget(self.info_label, 2, 0, 1, 2)
        grid.addWidget(self.marker_edit, 3, 0)
        grid.addWidget(self.mark_button, 3, 1)
        self.set_recording(False)

    # -- the file ------------------------------------------------------------------------------------

    def folder(self) -> Path:
        """Where recordings go by default (the last folder used)."""
        settings = QSettings()
        return Path(str(settings.value(FOLDER_KEY, settings.value("last_folder", str(Path.home())))))

    def target(self) -> Path:
        """The file the next recording will write."""
        if self._chosen is not None:
            return self._chosen
        return self.folder() / time.strftime("vgyro_%Y%m%d_%H%M%S.csv")

    def set_target(self, path: str | Path, replace_ok: bool = False) -> None:
        """Record to ``path`` next (``replace_ok``: the operator already agreed to replace it)."""
        self._chosen = Path(path)
        self._replace_ok = replace_ok
        QSettings().setValue(FOLDER_KEY, str(self._chosen.resolve().parent))
        self._show_target()

    def choose_file(self) -> None:
        """Ask for the file to record to (the dialog asks before replacing an existing one)."""
        path, _ = QFileDialog.getSaveFileName(self, "Record to", str(self.target()), RECORD_FILTER)
        if path:
            if not Path(path).suffix:
                path += ".csv"
            self.set_target(path, replace_ok=Path(path).exists())

    def confirm_path(self, path: Path) -> bool | None:
        """Whether ``path`` may be replaced: False when it does not exist, True if the operator agrees
        (or already did in the file dialog), None when they refuse."""
        if not path.exists():
            return False
        if self._replace_ok and path == self._chosen:
            return True
        answer = QMessageBox.question(
            self, "Replace recording?", f"{path} already exists.\nReplace it?",
            QMessageBox.Yes | QMessageBox.No, QMessageBox.No,
        )  # fmt: skip
        return True if answer == QMessageBox.Yes else None

    def recording_finished(self) -> None:
        """The file was used: the next recording gets a new name (nothing is replaced by accident)."""
        self._chosen = None
        self._replace_ok = False
        self._show_target()

    def _show_target(self) -> None:
        kind = "Chosen file" if self._chosen is not None else "Next file (automatic name)"
        self.file_label.setText(f"<span style='color:#555'>{kind}:</span><br>{self.target()}")

    # -- state --------------------------------------------------------------------------------------

    def set_recording(self, recording: bool, path: Path | None = None) -> None:
        """Show whether a recording runs (to ``path``)."""
        self._recording = recording
        self.record_button.setText("Stop recording" if recording else "Record")
        self.record_button.setStyleSheet(STOP_STYLE if recording else RECORD_STYLE)
        self.choose_button.setEnabled(not recording)
        if recording and path is not None:
            self.file_label.setText(f"<span style='color:#c62828'><b>Recording to:</b></span><br>{path}")
        else:
            self._show_target()

    def set_progress(self, seconds: float, size_bytes: int, frames: int) -> None:
        """Show the duration (s), the file's size (bytes) and the rows written."""
        h, rest = divmod(int(seconds), 3600)
        m, s = divmod(rest, 60)
        self.info_label.setText(
            f"<b style='color:#c62828'>&#9679; REC {h:02d}:{m:02d}:{s:02d}</b> &nbsp; "
            f"{_size(size_bytes)} &nbsp; {frames:,} frames"
        )

    def set_idle_text(self, text: str) -> None:
        """The line under the buttons when not recording."""
        self.info_label.setText(text)

    def _mark(self) -> None:
        self.mark_clicked.emit(self.marker_edit.text().strip())
        self.marker_edit.clear()


def _size(size_bytes: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size_bytes >= scale:
            return f"{size_bytes / scale:.1f} {unit}"
    return f"{size_bytes} B"
