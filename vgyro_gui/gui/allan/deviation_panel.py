"""The Allan tab's deviation selector: the modified Allan, Hadamard or total deviation of each gyro,
drawn dashed with its 68.3 % band beside the Allan deviation (which the noise-term fit stays on),
and the button that exports every deviation's curve (:func:`.kalibr_export.export_curves`).

The deviation runs in its own :class:`~vgyro_gui.gui.workers.TaskRunner` after each analysis of the
tab (same sample range, rate, detrending and tau grid), so the plot never waits for it.
"""

from __future__ import annotations

from pathlib import Path

import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox, QFileDialog, QGroupBox, QHBoxLayout, QLabel, QPushButton, QVBoxLayout

from vgyro_gui.gui.workers import TaskRunner

#: combo entries: (label, deviation kind)
CHOICES = (
    ("Allan deviation only", "adev"),
    ("+ modified Allan (MDEV)", "mdev"),
    ("+ Hadamard, overlapping (HDEV)", "hdev"),
    ("+ total (TOTDEV)", "totdev"),
)
SHORT = {"mdev": "MDEV", "hdev": "HDEV", "totdev": "TOTDEV"}


def compute(recording, request, kind: str, progress=None) -> tuple:
    """``((gyro, AllanResult), ...)``: deviation ``kind`` of the part of ``recording`` requested."""
    from vgyro_gui.core.allan.deviations import deviation
    from vgyro_gui.core.analysis import analysed_gyros
    from vgyro_gui.core.progress import scaled
    from vgyro_gui.workspace.selection import select_range

    part = select_range(recording, request.t_start, request.t_stop, request.rate_hz)
    settings = request.settings()
    data, rate = analysed_gyros(part, settings)
    n = data.shape[1]
    curves = []
    for i, name in enumerate(part.names):
        part_progress = scaled(progress, i / n, (i + 1) / n)
        curves.append((name, deviation(data[:, i], rate, kind, settings.taus, progress=part_progress)))
    return tuple(curves)


#: what the panel says under the selector (and each curve's own note, when it has one)
NOTE = "Drawn dashed with its 68 % band; the noise-term fit stays on the Allan deviation."


class DeviationPanel(QGroupBox):
    """The selector and the curve export of an ``AllanTab`` (which it watches: ``analysis_ready``)."""

    def __init__(self, tab) -> None:
        super().__init__("Compare with")
        self.tab = tab
        self.kind = QComboBox()
        for label, kind in CHOICES:
            self.kind.addItem(label, kind)
        self.kind.setToolTip("Draw another deviation beside the Allan deviation, as Stable32 computes it")
        self.kind.currentIndexChanged.connect(self.refresh)
        self.kind.currentIndexChanged.connect(lambda _index: tab.state.set(deviation=self.selected))
        self.note = QLabel(NOTE)
        self.note.setWordWrap(True)
        self.export_button = QPushButton("Export curves...")
        self.export_button.setToolTip("Every deviation of every gyro: tau, value, 68 % bounds, n (CSV)")
        self.export_button.clicked.connect(self.export)
        row = QHBoxLayout()
        row.addWidget(self.kind, 1)
        row.addWidget(self.export_button)
        layout = QVBoxLayout(self)
        layout.addLayout(row)
        layout.addWidget(self.note)
        self.runner = TaskRunner(self)
        self.runner.finished.connect(self._draw)
        self.runner.failed.connect(self.tab.error.emit)
        self.shown: tuple = ()
        tab.analysis_ready.connect(lambda _analysis: self.refresh())

    @property
    def selected(self) -> str:
        return self.kind.currentData()

    def select(self, kind: str) -> None:
        """Choose the deviation drawn (``"adev"``, ``"mdev"``, ...); a kind this version lacks is ignored."""
        index = self.kind.findData(kind)
        if index >= 0:
            self.kind.setCurrentIndex(index)

    def drawn(self) -> str:
        """What the Allan plot draws: "Allan deviation", or with the one compared ("... and MDEV")."""
        return "Allan deviation" + (f" and {SHORT[self.selected]}" if self.selected in SHORT else "")

    def curve_name(self, gyro: str) -> str:
        return f"{gyro} {SHORT[self.selected]}"

    def refresh(self) -> None:
        """Remove the drawn deviation and compute the selected one for the tab's current analysis."""
        for name in [n for n in self.tab.plot.curve_names() if n.rsplit(" ", 1)[-1] in SHORT.values()]:
            self.tab.plot.remove_curve(name)
        self.shown = ()
        self.note.setText(NOTE)
        if self.selected == "adev" or self.tab.recording is None or self.tab.analysis is None:
            self.runner.cancel()
            return
        recording, request, kind = (
            self.tab.analysed_recording(),
            self.tab.state.settings.request(),
            self.selected,
        )
        self.runner.submit(lambda progress: (kind, compute(recording, request, kind, progress)))

    def _draw(self, payload) -> None:
        kind, curves = payload
        if kind != self.selected:
            return
        self.shown = curves
        notes = [f"{name}: {result.note}" for name, result in curves if result.note]
        self.note.setText("\n".join([NOTE, *notes]))  # e.g. the total deviation on the longest stretch
        for name, result in curves:
            color = self.tab.plot.curve_color(name) if name in self.tab.plot.curve_names() else "#555555"
            self.tab.plot.add_curve(self.curve_name(name), result, color, band=True, width=1.5)
            item = self.tab.plot.curve_item(self.curve_name(name))
            item.setPen(pg.mkPen(color, width=1.5, style=Qt.DashLine))
            item.setSymbol("t")

    def export(self) -> None:
        """Ask for a file and write every deviation's curve (the tab's ``error`` says why not)."""
        from vgyro_gui.gui.allan.export import CURVE_SUFFIX

        if self.tab.analysis is None:
            self.tab.error.emit("nothing to export yet: open a recording and let the analysis finish")
            return
        path, _ = QFileDialog.getSaveFileName(
            self, "Export Allan curves", str(Path.home() / f"allan{CURVE_SUFFIX}"), f"CSV (*{CURVE_SUFFIX})"
        )
        if path:
            self.tab.export_to(path if path.lower().endswith(CURVE_SUFFIX) else path + CURVE_SUFFIX)

    def shutdown(self) -> None:
        self.runner.shutdown()
