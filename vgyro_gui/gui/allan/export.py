"""Export of the Allan tab: the plot as PNG/SVG, the coefficient files of :mod:`vgyro_gui.io.results`
(CSV, JSON), the Kalibr ``imu.yaml`` (:mod:`.kalibr_export`), the Allan curves of every deviation
(``*.allan.csv``) and the characterisation report (``.html``, :mod:`.report_export`), chosen by the
file's name.

A plot exported carries its caption (:mod:`.plot_caption`): the title and the record above the plot,
each gyro's coefficients (with their 1-sigma, bounds and flags) and the table's warnings under it,
drawn into the PNG's pixels and written as the SVG's text; the image grows by the caption's height.

The save dialog opens where the last Allan export went (QSettings :data:`EXPORT_FOLDER_KEY`), else
in the recording's folder, else in the folder files were last opened from, else the home folder
(:func:`default_export_path`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from pyqtgraph import exporters
from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QRectF, QSettings, Qt
from PySide6.QtGui import QColor, QFont, QFontMetricsF, QImage, QPainter
from PySide6.QtSvg import QSvgGenerator

from vgyro_gui.errors import DataError
from vgyro_gui.gui.allan.plot_caption import Caption, plot_caption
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


#: the caption's text height as a share of the image's width (18 px on a 1600 px PNG), never below
#: :data:`MIN_TEXT_PX`; the title is :data:`TITLE_SCALE` times larger
TEXT_SHARE = 1 / 90
MIN_TEXT_PX = 11
TITLE_SCALE = 1.3
#: the caption's margin, in text heights
MARGIN = 0.8


def _fonts(width: float) -> tuple[QFont, QFont]:
    """The caption's (title, text) fonts for an image ``width`` px wide."""
    size = max(MIN_TEXT_PX, round(width * TEXT_SHARE))
    text = QFont()
    text.setPixelSize(size)
    title = QFont(text)
    title.setPixelSize(round(size * TITLE_SCALE))
    title.setBold(True)
    return title, text


def _block_height(lines: Sequence[str], font: QFont, width: float) -> float:
    """Pixels the ``lines`` take in ``font``, word-wrapped at ``width``."""
    metrics = QFontMetricsF(font)
    return sum(
        metrics.boundingRect(QRectF(0, 0, width, 1e6), Qt.TextWordWrap, line).height() for line in lines
    )


def _draw_block(
    painter: QPainter, lines: Sequence[str], font: QFont, x: float, y: float, width: float
) -> float:
    """Draw ``lines`` word-wrapped from (``x``, ``y``); the ``y`` under them."""
    painter.setFont(font)
    for line in lines:
        height = _block_height([line], font, width)
        painter.drawText(QRectF(x, y, width, height), Qt.TextWordWrap, line)
        y += height
    return y


def _caption_heights(caption: Caption | None, width: float) -> tuple[float, float]:
    """Pixels of the caption above the plot (title, record) and under it (coefficients, warnings)."""
    if caption is None:
        return 0.0, 0.0
    title, text = _fonts(width)
    pad = MARGIN * text.pixelSize()
    inner = width - 2 * pad
    top = _block_height([caption.title], title, inner) + _block_height([caption.record], text, inner)
    bottom = _block_height([*caption.coefficients, *caption.warnings], text, inner)
    return top + 2 * pad, bottom + 2 * pad


def _paint(
    painter: QPainter, width: float, plot_height: float, caption, draw_plot: Callable[[QRectF], None]
) -> None:
    """White ground, the caption's top, the plot (``draw_plot`` into its rectangle), the caption's
    bottom."""
    top, bottom = _caption_heights(caption, width)
    painter.fillRect(QRectF(0, 0, width, top + plot_height + bottom), QColor("white"))
    draw_plot(QRectF(0, top, width, plot_height))
    if caption is None:
        return
    title, text = _fonts(width)
    pad = MARGIN * text.pixelSize()
    painter.setPen(QColor("#202020"))
    y = _draw_block(painter, [caption.title], title, pad, pad, width - 2 * pad)
    _draw_block(painter, [caption.record], text, pad, y, width - 2 * pad)
    _draw_block(
        painter,
        [*caption.coefficients, *caption.warnings],
        text,
        pad,
        top + plot_height + pad,
        width - 2 * pad,
    )


def _svg_bytes(item, caption: Caption | None) -> bytes:
    """Render ``item``'s part of its scene, with ``caption``, into an SVG drawing, its bytes.

    Qt's own generator, not pyqtgraph's ``SVGExporter``: pyqtgraph 0.14's exporter fails on the
    closed paths the confidence bands make (``ValueError`` in ``correctCoordinates``, pyqtgraph
    issue #3495).
    """
    source = item.sceneBoundingRect()
    width = source.width()
    top, bottom = _caption_heights(caption, width)
    height = top + source.height() + bottom
    generator = QSvgGenerator()
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    generator.setOutputDevice(buffer)
    generator.setSize(QRectF(0, 0, width, height).size().toSize())
    generator.setViewBox(QRectF(0, 0, width, height))
    generator.setTitle(caption.title if caption is not None else "vgyro Allan deviation")
    painter = QPainter(generator)
    try:
        _paint(
            painter, width, source.height(), caption, lambda rect: item.scene().render(painter, rect, source)
        )
    finally:
        painter.end()
    buffer.close()
    return bytes(data.data())


def _png_bytes(item, caption: Caption | None, width_px: int) -> bytes:
    """``item`` as a PNG ``width_px`` wide, with ``caption`` above and under the plot."""
    exporter = exporters.ImageExporter(item)
    exporter.parameters()["width"] = width_px
    exporter.parameters()["background"] = QColor("white")
    plot = exporter.export(toBytes=True)
    if caption is None or plot is None or plot.isNull():
        return png_bytes(plot)
    top, bottom = _caption_heights(caption, plot.width())
    image = QImage(plot.width(), round(top + plot.height() + bottom), QImage.Format_RGB32)
    painter = QPainter(image)
    painter.setRenderHint(QPainter.TextAntialiasing)
    try:
        _paint(
            painter,
            plot.width(),
            plot.height(),
            caption,
            lambda rect: painter.drawImage(rect.topLeft(), plot),
        )
    finally:
        painter.end()
    return png_bytes(image)


def tab_caption(tab) -> Caption:
    """The caption of an ``AllanTab``'s plot: its recording, analysis and table as shown."""
    panel, recording = tab.fit_panel, tab.recording
    detail = tab.workspace.request.describe(None if recording is None else recording.rate_hz)
    return plot_caption(
        recording,
        tab.analysis,
        panel.mode,
        panel.payload(),
        panel.table.warning,
        detail,
        tab.deviations.drawn(),
    )


def export_plot(item, path: str | Path, width_px: int = 1600, caption: Caption | None = None) -> None:
    """Save a pyqtgraph item (a plot or a whole layout) as PNG (``width_px`` wide) or SVG, by suffix,
    with ``caption`` (:mod:`.plot_caption`) above and under the plot."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".svg", ".png"):
        raise DataError(f"{path}: a plot is saved as .png or .svg, not {suffix or 'no suffix'}")
    with export_ready(item.scene()):  # no crosshair in the file
        data = _svg_bytes(item, caption) if suffix == ".svg" else _png_bytes(item, caption, width_px)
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
        export_plot(tab.plot.graphics.ci, path, caption=tab_caption(tab))
    return ()
