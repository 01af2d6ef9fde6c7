"""The Allan tab's Kalibr ``imu.yaml`` and Allan-curve exports, one implementation with ``vgyro analyze``.

The Kalibr file takes the selected gyro's N and K (the slope fits where they have a value, else the
joint fit), the accelerometer values from the recording's ``acc*`` channels (the same analysis of
the same sample range, in m/s^2) or, when it has none, from :class:`AccelerometerDialog`.

Both read every sample (the accelerometers' analysis; all four deviations of every gyro), so each is
prepared on the GUI thread (what the tab shows, the dialog) and returned as a job, ``job(progress)
-> notes``, that the tab runs in a worker: the window stays responsive on a long recording.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from PySide6.QtGui import QDoubleValidator
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QLabel,
    QLineEdit,
    QWidget,
)

from vgyro_gui.core.progress import ProgressCallback, report
from vgyro_gui.errors import DataError

#: an export prepared on the GUI thread: ``job(progress)`` computes and writes, returns the notes
ExportJob = Callable[[ProgressCallback], tuple[str, ...]]


class AccelerometerDialog(QDialog):
    """Asks for Kalibr's two accelerometer densities in SI (the recording has no accelerometer)."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle("Kalibr needs the accelerometer")
        self.noise_density = QLineEdit(placeholderText="e.g. 2.0e-3")
        self.random_walk = QLineEdit(placeholderText="e.g. 3.0e-4")
        for edit in (self.noise_density, self.random_walk):
            validator = QDoubleValidator(0.0, 1e6, 12, edit)
            validator.setNotation(QDoubleValidator.ScientificNotation)
            edit.setValidator(validator)
            edit.textChanged.connect(self._check)
        self.buttons = QDialogButtonBox(QDialogButtonBox.Save | QDialogButtonBox.Cancel)
        self.buttons.accepted.connect(self.accept)
        self.buttons.rejected.connect(self.reject)
        form = QFormLayout(self)
        note = QLabel(
            "The recording has no accelerometer (acc*) columns, and Kalibr's imu.yaml needs "
            "accelerometer_noise_density and accelerometer_random_walk. Give them in SI (from the "
            "accelerometer's datasheet or its own Allan analysis):"
        )
        note.setWordWrap(True)
        form.addRow(note)
        form.addRow("noise density [m/s²/√Hz]", self.noise_density)
        form.addRow("random walk [m/s³/√Hz]", self.random_walk)
        form.addRow(self.buttons)
        self._check()

    def values(self) -> tuple[float, float] | None:
        """Both densities, or None while either is not a positive number."""
        try:
            values = float(self.noise_density.text()), float(self.random_walk.text())
        except ValueError:
            return None
        return values if all(v > 0 for v in values) else None

    def _check(self) -> None:
        self.buttons.button(QDialogButtonBox.Save).setEnabled(self.values() is not None)


def _part(tab):
    """The recording's sample range the tab analysed, and the request."""
    from vgyro_gui.workspace.selection import select_range

    request = tab.controls.request()
    return select_range(tab.recording, request.t_start, request.t_stop, request.rate_hz), request


def export_kalibr(tab, path) -> ExportJob | None:
    """The job writing the Kalibr file of the tab's active gyro, or None when the user cancelled."""
    from vgyro_gui.core.analysis import analyze_channels
    from vgyro_gui.io.kalibr import write_kalibr_yaml
    from vgyro_gui.io.loader import aux_unit
    from vgyro_gui.io.rosbag import rostopic_of

    part, request = _part(tab)
    gyro = tab.fit_panel.active_gyro
    names = [n for n in part.aux if aux_unit(n) == "m/s^2"]
    given: tuple[float | None, float | None] = (None, None)
    if not names:
        dialog = AccelerometerDialog(tab)
        if dialog.exec() != QDialog.Accepted or dialog.values() is None:
            return None
        given = dialog.values()
    export = replace(
        tab.coefficient_export(),
        joint_gyros=tuple((g.name, g.joint.terms) for g in tab.analysis.gyros),
        rostopic=rostopic_of(tab.recording, gyro),
    )
    settings = request.settings()

    def job(progress: ProgressCallback) -> tuple[str, ...]:
        accels = ()
        if names:
            analysis = analyze_channels(part, names, settings, progress)
            accels = tuple((g.name, g.joint.terms) for g in analysis.gyros)
        return write_kalibr_yaml(path, replace(export, accels=accels), gyro, *given)

    return job


def export_curves(tab, path) -> ExportJob:
    """The job writing every deviation of every gyro, with bounds, on the tab's range, grid and
    detrending."""
    from vgyro_gui.core.allan.deviations import deviation_curves
    from vgyro_gui.core.analysis import analysed_gyros
    from vgyro_gui.io.results import write_allan_curve_csv

    part, request = _part(tab)
    settings = request.settings()
    source = None if tab.recording.path is None else str(tab.recording.path)
    analysed = tab.analysis.samples if tab.analysis is not None else None

    def job(progress: ProgressCallback) -> tuple[str, ...]:
        data, rate = analysed_gyros(part, settings)
        curves = []
        for i, name in enumerate(part.names):
            report(progress, i / len(part.names))
            curves.append((name, deviation_curves(data[:, i], rate, taus=settings.taus)))
        if not curves:
            raise DataError(f"{path}: nothing to export")
        used = analysed if analysed is not None else int(np.isfinite(data).any(axis=1).sum())
        write_allan_curve_csv(path, tuple(curves), rate, used, source)  # samples used, not the span
        return ()

    return job
