"""The Allan tab's Kalibr ``imu.yaml`` and Allan-curve exports, one implementation with ``vgyro analyze``.

The Kalibr file takes the selected gyro's N and K (the slope fits where they have a value, else the
joint fit; while the tab shows accelerometers, the gyros' joint fit, the largest over the gyros as
``vgyro analyze --kalibr`` takes them), and the accelerometer values from :class:`AccelerometerDialog`.
With ``acc*`` channels the dialog comes filled from their fit, picked as the CLI picks them (the
largest axis, a 2-sigma bound only where no axis identifies the term): the fit shown when the tab
shows the accelerometers, else their own analysis of the same sample range (run first in the tab's
accelerometer worker, :mod:`.channel_analysis`: the dialog opens when it is done, :data:`PENDING`).
The dialog says which axis and which terms each value is from and whether it is a bound; left as
filled, the file's comments say the same (as the CLI's); edited, the values are written as given
(as ``--accel-noise-density`` / ``--accel-random-walk``).

The curves read every sample (all four deviations of every channel), so they are prepared on the
GUI thread and returned as a job, ``job(progress) -> notes``, that the tab runs in a worker: the
window stays responsive on a long recording. The Kalibr file is returned as a job too.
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
#: what :func:`export_kalibr` returns while the accelerometers are analysed first
PENDING = "pending"
#: the significant digits the dialog's fields are filled with (a field left as filled writes the
#: fit's own value, to the Kalibr file's 10 digits)
FILLED_DIGITS = 6
NO_ACCELEROMETER = (
    "The recording has no accelerometer (acc*) columns, and Kalibr's imu.yaml needs "
    "accelerometer_noise_density and accelerometer_random_walk. Give them in SI (from the "
    "accelerometer's datasheet or its own Allan analysis):"
)


class AccelerometerDialog(QDialog):
    """Kalibr's two accelerometer densities in SI: asked for (the recording has no accelerometer),
    or filled from the accelerometers' fit, ``measured`` (the two ``io.kalibr.KalibrValue``), and
    editable."""

    def __init__(self, parent: QWidget | None = None, measured=None) -> None:
        super().__init__(parent)
        self.measured = measured
        self.setWindowTitle("Kalibr: the accelerometer" if measured else "Kalibr needs the accelerometer")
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
        self.note = QLabel(NO_ACCELEROMETER if measured is None else measured_text(measured))
        self.note.setWordWrap(True)
        self.note.setMinimumWidth(420)
        form.addRow(self.note)
        form.addRow("noise density [m/s²/√Hz]", self.noise_density)
        form.addRow("random walk [m/s³/√Hz]", self.random_walk)
        form.addRow(self.buttons)
        self._filled = ("", "")
        if measured is not None:
            self._filled = tuple(f"{v.si:.{FILLED_DIGITS}g}" for v in measured)
            self.noise_density.setText(self._filled[0])
            self.random_walk.setText(self._filled[1])
        self._check()

    def given(self) -> tuple[float | None, float | None]:
        """The values to write as given, or ``(None, None)`` to write the fit's (fields as filled)."""
        texts = (self.noise_density.text(), self.random_walk.text())
        if self.measured is not None and texts == self._filled:
            return None, None
        values = self.values()
        return (None, None) if values is None else values

    def values(self) -> tuple[float, float] | None:
        """Both densities, or None while either is not a positive number."""
        try:
            values = float(self.noise_density.text()), float(self.random_walk.text())
        except ValueError:
            return None
        return values if all(v > 0 for v in values) else None

    def _check(self) -> None:
        self.buttons.button(QDialogButtonBox.Save).setEnabled(self.values() is not None)


def measured_text(measured) -> str:
    """What the dialog says of the values it was filled with: each one's axis, term and whether it
    is a 2-sigma bound (``io.kalibr.origin_text``, the Kalibr file's comments)."""
    from vgyro_gui.io.kalibr import origin_text

    lines = [f"{v.key}: {origin_text(v)}" for v in measured]
    return (
        "Filled from the accelerometers' fit (the largest axis; a bound only where no axis identifies "
        "the term):\n" + "\n".join(lines) + "\nLeave them to write the fit's values (the file's "
        "comments say where each is from), or type others (written as given)."
    )


def _part(tab):
    """The tab's analysed recording's sample range (its gyros, or its accelerometer axes), and the
    request."""
    from vgyro_gui.workspace.selection import select_range

    request = tab.controls.request()
    recording = tab.analysed_recording()
    return select_range(recording, request.t_start, request.t_stop, request.rate_hz), request


def _gyro_export(tab):
    """``(CoefficientExport of the gyros, gyro)``: the terms shown and the active gyro; while the tab
    shows accelerometers, the gyros' joint fit and no gyro chosen (the largest)."""
    from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms

    if not tab.showing_accelerometers():
        export = tab.coefficient_export()
        joint = tuple((g.name, g.joint.terms) for g in tab.analysis.gyros)
        return replace(export, joint_gyros=joint), tab.fit_panel.active_gyro
    gyros = tab.workspace.analysis_for(tab.recording, tab.controls.request())
    if gyros is None:
        raise DataError(
            "Kalibr needs the gyros' terms of this range: show the gyros (Sensors: gyros) once, "
            "then export again"
        )
    joint = tuple((g.name, g.joint.terms) for g in gyros.gyros)
    mode = tab.fit_panel.mode
    none = NoiseTerms(**{t: Coefficient(None, None, None, TERM_INFO[t].unit) for t in TERMS})
    shown = joint if mode == "joint" else tuple((n, none) for n, _ in joint)  # the joint fit's, so named
    export = replace(tab.coefficient_export(), gyros=shown, joint_gyros=joint, accels=())
    return export, None


def _accelerometer_terms(tab):
    """``((name, NoiseTerms), ...)`` of the accelerometer fit the Kalibr file takes: the one shown, or
    the axes' own analysis' joint fits; None while that analysis is not there (it is started)."""
    if tab.showing_accelerometers():
        return tab.fit_panel.payload()
    recording, request, names = tab.recording, tab.controls.request(), tab.state.accelerometers
    analysis = tab.accelerometers.analysis_for(recording, request, names)
    if analysis is None:
        return None
    return tuple((g.name, g.joint.terms) for g in analysis.gyros)


def export_kalibr(tab, path) -> ExportJob | str | None:
    """The job writing the Kalibr file (module docstring), None when the user cancelled, or
    :data:`PENDING` while the accelerometers are analysed first (the export resumes when done)."""
    from vgyro_gui.io.kalibr import kalibr_values, write_kalibr_yaml
    from vgyro_gui.io.rosbag import rostopic_of

    export, gyro = _gyro_export(tab)
    accels: tuple = ()
    measured = None
    if tab.state.accelerometers:
        found = _accelerometer_terms(tab)
        if found is None:
            _resume_after_accelerometers(tab, path)
            return PENDING
        accels = found
        measured = kalibr_values(replace(export, accels=accels), gyro)[:2]
    dialog = AccelerometerDialog(tab, measured)
    if dialog.exec() != QDialog.Accepted or dialog.values() is None:
        return None
    given = dialog.given()
    export = replace(export, accels=accels, rostopic=rostopic_of(tab.recording, gyro))

    def job(progress: ProgressCallback) -> tuple[str, ...]:
        return write_kalibr_yaml(path, export, gyro, *given)

    return job


def _resume_after_accelerometers(tab, path) -> None:
    """Analyse the accelerometers for the Kalibr file, and export it again when done (once; a
    failure or a cancel ends the wait, the tab says why)."""
    runner = tab.accelerometers

    def done(*_args) -> None:
        for signal, slot in ((runner.finished, resume), (runner.failed, done), (runner.cancelled, done)):
            signal.disconnect(slot)

    def resume(_analysis) -> None:
        done()
        tab.export_to(path)

    runner.finished.connect(resume)
    runner.failed.connect(done)
    runner.cancelled.connect(done)
    runner.request(tab.recording, tab.controls.request(), tab.state.accelerometers)


def export_curves(tab, path) -> ExportJob:
    """The job writing every deviation of every gyro (or accelerometer axis, in m/s^2, when the tab
    shows them), with bounds, on the tab's range, grid and detrending."""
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
        axes = part.names if tab.showing_accelerometers() else ()  # their curves in m/s^2
        write_allan_curve_csv(path, tuple(curves), rate, used, source, axes)  # samples used, not the span
        return ()

    return job
