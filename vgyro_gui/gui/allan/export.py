"""Export of the Allan tab: the plot as PNG/SVG, the coefficient files of :mod:`vgyro_gui.io.results`
(CSV, JSON), the Kalibr ``imu.yaml`` (:mod:`.kalibr_export`), the Allan curves of every deviation
(``*.allan.csv``) and the characterisation report (``.html``, :mod:`.report_export`), chosen by the
file's name.

The save dialog opens where the last Allan export went (QSettings :data:`EXPORT_FOLDER_KEY`), else
in the recording's folder, else in the folder files were last opened from, else the home folder
(:func:`default_export_path`).
"""

from __future__ import annotations

from pathlib import Path

from pyqtgraph import exporters
from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QRectF, QSettings
from PySide6.QtGui import QColor, QPainter
from PySide6.QtSvg import QSvgGenerator

from vgyro_gui.errors import DataError
from vgyro_gui.gui.widgets.allan_plot import export_ready
from vgyro_gui.gui.widgets.image_bytes import png_bytes
from vgyro_gui.io.outputs import write_output
from vgyro_gui.io.results import write_coefficients_csv, write_coefficients_json

CURVE_SUFFIX = ".allan.csv"
#: QSettings key of the folder the last Allan export was written to
EXPORT_FOLDER_KEY = "allan/export_folder"
#: QSettings key of the folder files were last opened from (the main window's)
OPEN_FOLDER_KEY = "last_folder"
EXPORT_FILTERS = {
    "Coefficients, CSV (*.csv)": ".csv",
    "Coefficients, JSON (*.json)": ".json",
    "Kalibr IMU noise model, selected gyro (*.yaml)": ".yaml",
    "Allan curves: every deviation with bounds, CSV (*.allan.csv)": CURVE_SUFFIX,
    "Plot, PNG image (*.png)": ".png",
    "Plot, SVG drawing (*.svg)": ".svg",
    "Report: this recording, or the comparison when its page is shown, HTML (*.html)": ".html",
}


def default_export_path(recording) -> Path:
    """Where the export dialog starts: ``<recording stem>_allan.csv`` (``allan.csv`` without a file) in
    the last export folder, else the recording's folder, else the last opened folder, else home; a
    remembered folder that no longer exists is passed over."""
    settings = QSettings()
    source = None if recording is None else getattr(recording, "path", None)
    candidates = [
        settings.value(EXPORT_FOLDER_KEY),
        None if source is None else Path(source).resolve().parent,
        settings.value(OPEN_FOLDER_KEY),
    ]
    folder = next((Path(str(c)) for c in candidates if c and Path(str(c)).is_dir()), Path.home())
    return folder / (f"{Path(source).stem}_allan.csv" if source is not None else "allan.csv")


def remember_export_folder(path: str | Path) -> None:
    """Keep ``path``'s folder as the next export's starting folder."""
    QSettings().setValue(EXPORT_FOLDER_KEY, str(Path(path).resolve().parent))


def _svg_bytes(item) -> bytes:
    """Render ``item``'s part of its scene into an SVG drawing, its bytes.

    Qt's own generator, not pyqtgraph's ``SVGExporter``: pyqtgraph 0.14's exporter fails on the
    closed paths the confidence bands make (``ValueError`` in ``correctCoordinates``, pyqtgraph
    issue #3495).
    """
    source = item.sceneBoundingRect()
    generator = QSvgGenerator()
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    generator.setOutputDevice(buffer)
    generator.setSize(source.size().toSize())
    generator.setViewBox(QRectF(0, 0, source.width(), source.height()))
    generator.setTitle("vgyro Allan deviation")
    painter = QPainter(generator)
    try:
        painter.fillRect(QRectF(0, 0, source.width(), source.height()), QColor("white"))
        item.scene().render(painter, QRectF(0, 0, source.width(), source.height()), source)
    finally:
        painter.end()
    buffer.close()
    return bytes(data.data())


def export_plot(item, path: str | Path, width_px: int = 1600) -> None:
    """Save a pyqtgraph item (a plot or a whole layout) as PNG (``width_px`` wide) or SVG, by suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".svg", ".png"):
        raise DataError(f"{path}: a plot is saved as .png or .svg, not {suffix or 'no suffix'}")
    with export_ready(item.scene()):  # no crosshair in the file
        if suffix == ".svg":
            data = _svg_bytes(item)
        else:
            exporter = exporters.ImageExporter(item)
            exporter.parameters()["width"] = width_px
            exporter.parameters()["background"] = QColor("white")
            data = png_bytes(exporter.export(toBytes=True))
    if not data:
        raise OSError(f"the image could not be made for {path}")
    write_output(path, lambda stream: stream.write(data), binary=True, what="plot")  # io.outputs' policy


def export_file(path: str | Path, tab):
    """Write what ``path``'s name asks for from an ``AllanTab``: ``.allan.csv`` (curves), ``.csv``,
    ``.json``, ``.yaml`` (Kalibr), ``.png``, ``.svg`` or ``.html`` (the report).

    Returns the notes for the user (a tuple) when written here; for the curves and the Kalibr file,
    which read every sample, a job (:data:`.kalibr_export.ExportJob`) for a worker, which writes the
    file and returns the notes; ``None`` when the user cancelled a question on the way.
    """
    from vgyro_gui.gui.allan.kalibr_export import export_curves, export_kalibr
    from vgyro_gui.gui.allan.report_export import write_tab_report

    name = Path(path).name.lower()
    suffix = Path(path).suffix.lower()
    if name.endswith(CURVE_SUFFIX):
        return export_curves(tab, path)
    if suffix in (".html", ".htm"):  # the characterisation report (gui.allan.report_export)
        return write_tab_report(tab, path, members=tab.showing_comparison())
    if suffix == ".csv":
        write_coefficients_csv(path, tab.coefficient_export())
    elif suffix == ".json":
        write_coefficients_json(path, tab.coefficient_export())
    elif suffix in (".yaml", ".yml"):
        return export_kalibr(tab, path)
    else:
        export_plot(tab.plot.graphics.ci, path)
    return ()
