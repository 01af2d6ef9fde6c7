"""Export a fusion run: JSON (``vgyro fuse --json``'s document plus the tab's extras), a CSV of the
results table, and a self-contained HTML report with the figures embedded as PNG data URIs
(exported with pyqtgraph's ``ImageExporter``)."""

from __future__ import annotations

import base64
import csv
import html
import json
from collections.abc import Sequence
from pathlib import Path

from pyqtgraph.exporters import ImageExporter

from vgyro_gui import __version__
from vgyro_gui.core.fusion.pipeline import FusionResult
from vgyro_gui.errors import DataError
from vgyro_gui.gui.fusion.comparison_table import COLUMNS as COMPARISON_COLUMNS
from vgyro_gui.gui.fusion.comparison_table import comparison_rows
from vgyro_gui.gui.fusion.digits import UNKNOWN_DIGITS
from vgyro_gui.gui.fusion.results import arma_text, fmt, result_rows, setup_text, std_errors, std_text
from vgyro_gui.gui.fusion.tables import term_text
from vgyro_gui.gui.widgets.allan_plot import export_ready
from vgyro_gui.gui.widgets.image_bytes import png_bytes
from vgyro_gui.io.outputs import check_output, write_output
from vgyro_gui.io.results import fusion_to_json
from vgyro_gui.workspace.fusion_state import TERM_FIELDS

#: width of the exported figures, pixels
FIGURE_WIDTH = 1100
FORMATS = {".html": "HTML report", ".htm": "HTML report", ".json": "JSON", ".csv": "CSV table"}


def run_to_json(r: FusionResult) -> dict[str, object]:
    """``vgyro fuse --json``'s document for this run, plus how the ARMA order and rho were chosen."""
    doc = fusion_to_json(r)
    doc["gui"] = {
        "arma_selection": r.arma_selection,
        "arma_scores": [{"order": list(k), "score": v} for k, v in sorted(r.arma_scores.items())],
        "correlation_edited": r.correlation_given,
        "version": __version__,
    }
    return doc


def table_rows(r: FusionResult) -> list[list[str]]:
    """The CSV rows: a header, one row per output, then the ratio and the ARMA parameters."""
    rows = [["output", "std_deg_s", "std_over_mean", "dynamic_rms_deg_s"]]
    for label, std, rms in result_rows(r):
        rows.append([label, repr(std), repr(std / r.mean_std), "" if rms is None else repr(rms)])
    rows.append(["ratio_vg1_over_vg2", repr(r.ratio), "", ""])
    a = r.arma
    for name, values in (("ar", a.ar), ("ma", a.ma)):
        for i, v in enumerate(values):
            rows.append([f"arma_{name}{i + 1}", repr(v), "", ""])
    rows.append(["arma_sigma2_deg2_s2", repr(a.sigma2), "", ""])
    rows.append(["arma_stationary", str(a.stationary), "", ""])
    rows.append(["arma_invertible", str(a.invertible), "", ""])
    return rows


def figure_png(item: object, width: int = FIGURE_WIDTH) -> bytes:
    """A pyqtgraph item (PlotItem, GraphicsLayout) rendered to PNG bytes at ``width`` pixels, without
    the crosshair."""
    exporter = ImageExporter(item)
    exporter.parameters()["width"] = width
    with export_ready(item.scene()):
        image = exporter.export(toBytes=True)
    return png_bytes(image)


def report_html(r: FusionResult, figures: Sequence[tuple[str, bytes]], source: str) -> str:
    """The HTML report: headline, table, ARMA model, parameters and the figures (PNG data URIs)."""
    esc = html.escape
    body_rows = "".join(
        f"<tr><td>{esc(label)}</td><td>{std_text(std, error)}</td><td>{std / r.mean_std:.3g}</td>"
        f"<td>{fmt(rms, UNKNOWN_DIGITS)}</td></tr>"
        for (label, std, rms), error in zip(result_rows(r), std_errors(r))
    )
    terms = "".join(
        f"<tr><td>{esc(t.name)}</td>"
        + "".join(f"<td>{esc(term_text(t, field))}</td>" for field in TERM_FIELDS)
        + f"<td>{esc(', '.join(f'{k}: {v}' for k, v in t.sources.items()))}</td></tr>"
        for t in r.terms
    )
    rho = "".join("<tr>" + "".join(f"<td>{v:.5g}</td>" for v in row) + "</tr>" for row in r.correlation)
    images = "".join(
        f"<figure><img alt='{esc(title)}' src='data:image/png;base64,{base64.b64encode(png).decode()}'>"
        f"<figcaption>{esc(title)}</figcaption></figure>"
        for title, png in figures
    )
    dynamic = "" if r.dynamic is None else f"<p>Dynamic check: {esc(r.dynamic.profile)}.</p>"
    comparison = "".join(
        "<tr>" + "".join(f"<td>{esc(cell)}</td>" for cell in row) + "</tr>" for row in comparison_rows(r)
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>vgyro fusion report</title>
<style>body{{font-family:sans-serif;max-width:1150px;margin:2em auto;color:#222}}
table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:4px 10px;text-align:right}}
td:first-child{{text-align:left}}.ratio{{font-size:2em;font-weight:bold}}img{{max-width:100%}}
figure{{margin:1.5em 0}}figcaption{{color:#555}}</style></head><body>
<h1>Virtual gyroscope fusion</h1><p>{esc(source)} &middot; vgyro {__version__}</p>
<p class="ratio">VG1 / VG2 = {fmt(r.ratio, 4)}</p><p>{esc(setup_text(r))}</p>
<table><tr><th>output</th><th>1σ (deg/s)</th><th>1σ / mean's</th><th>dynamic RMS (deg/s)</th></tr>
{body_rows}</table><p>{arma_text(r)}</p>{dynamic}
<h2>At equal bandwidth</h2><table><tr>{"".join(f"<th>{esc(c)}</th>" for c in COMPARISON_COLUMNS)}</tr>
{comparison}</table>
<h2>Parameters</h2><table><tr><th>gyro</th><th>N (deg/h^0.5)</th><th>K (deg/h^1.5)</th><th>Q (deg)</th>
<th>sources</th></tr>{terms}</table><p>Correlation between gyros:</p><table>{rho}</table>
<h2>Figures</h2>{images}</body></html>
"""


def export_run(path: str | Path, r: FusionResult, figures: Sequence[tuple[str, object]], source: str) -> None:
    """Write ``r`` to ``path`` as HTML, JSON or CSV, by the file's suffix.

    Raises
    ------
    DataError
        An unknown suffix, or a file that cannot be written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise DataError(f"{path}: unknown export format {suffix!r}; use .html, .json or .csv")
    check_output(path, force=True, inputs=(None if source == "live data" else source,), option="export file")
    if suffix == ".json":
        text = json.dumps(run_to_json(r), indent=1)
        write_output(path, lambda handle: handle.write(text), what="export")
    elif suffix == ".csv":
        rows = table_rows(r)
        write_output(
            path, lambda handle: csv.writer(handle, lineterminator="\r\n").writerows(rows), what="export"
        )
    else:
        text = report_html(r, [(title, figure_png(item)) for title, item in figures], source)
        write_output(path, lambda handle: handle.write(text), what="export")
