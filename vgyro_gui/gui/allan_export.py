"""Export of the Allan tab: coefficients as CSV, JSON and a Kalibr-style ``imu.yaml``; the plot as PNG/SVG.

The Kalibr file gives the continuous-time white-noise densities in SI units, converted from the
IEEE Std 952 coefficients (customary units) as

    gyroscope_noise_density [rad/s/sqrt(Hz)] = N [deg/h^0.5] * pi/180 / 60
    gyroscope_random_walk [rad/s^2/sqrt(Hz)] = K [deg/h^1.5] * pi/180 / 3600^1.5

(1 deg/h^0.5 = 1/60 deg/s^0.5 and deg/s^0.5 = deg/s/sqrt(Hz); 1 deg/h^1.5 = 3600^-1.5 deg/s^1.5).
The conversion is written into the file as comments, with the values it started from.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from pyqtgraph import exporters
from PySide6.QtCore import QRectF
from PySide6.QtGui import QColor, QPainter
from PySide6.QtSvg import QSvgGenerator

from vgyro_gui.core.noise_terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError

#: N [deg/h^0.5] -> gyroscope_noise_density [rad/s/sqrt(Hz)]
KALIBR_NOISE_DENSITY_FACTOR = math.pi / 180.0 / 60.0
#: K [deg/h^1.5] -> gyroscope_random_walk [rad/s^2/sqrt(Hz)]
KALIBR_RANDOM_WALK_FACTOR = math.pi / 180.0 / 3600.0**1.5
CSV_COLUMNS = (
    "gyro",
    "term",
    "symbol",
    "value",
    "sigma",
    "upper_bound",
    "unit",
    "method",
    "tau_min_s",
    "tau_max_s",
)
EXPORT_FILTERS = {
    "Coefficients, CSV (*.csv)": ".csv",
    "Coefficients, JSON (*.json)": ".json",
    "Kalibr IMU noise model, selected gyro (*.yaml)": ".yaml",
    "Plot, PNG image (*.png)": ".png",
    "Plot, SVG drawing (*.svg)": ".svg",
}


@dataclass(frozen=True)
class CoefficientExport:
    """What the coefficient files hold.

    Attributes
    ----------
    gyros : ``((name, NoiseTerms), ...)``, the coefficients shown (customary units, 1-sigma).
    mode : "range" (slope fits) or "joint".
    ranges : gyro -> term -> ``(tau_min, tau_max)`` [s] of each slope fit (range mode).
    rate_hz, samples, source : the data analysed (source: the file, or ``None``).
    settings : the analysis settings (JSON-ready).
    notes : what the user was told about the analysis.
    """

    gyros: tuple[tuple[str, NoiseTerms], ...]
    mode: str
    rate_hz: float
    samples: int
    source: str | None = None
    ranges: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    settings: dict[str, object] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def coefficient_rows(export: CoefficientExport) -> list[dict[str, object]]:
    """One row per gyro and term with the :data:`CSV_COLUMNS` (``None`` where there is no value)."""
    rows = []
    for name, terms in export.gyros:
        for t in TERMS:
            c = terms[t]
            tau = export.ranges.get(name, {}).get(t) if export.mode == "range" else None
            rows.append(
                {
                    "gyro": name,
                    "term": t,
                    "symbol": TERM_INFO[t].symbol,
                    "value": c.value,
                    "sigma": c.sigma,
                    "upper_bound": c.upper_bound,
                    "unit": c.unit,
                    "method": "slope fit" if export.mode == "range" else "joint fit",
                    "tau_min_s": None if tau is None else tau[0],
                    "tau_max_s": None if tau is None else tau[1],
                }
            )
    return rows


def write_csv(path: str | Path, export: CoefficientExport) -> None:
    """Coefficients as CSV (empty cells for no value); the source and settings as ``#`` comments."""
    with open(path, "w", newline="", encoding="utf-8") as handle:
        handle.write(
            f"# vgyro Allan coefficients ({export.mode} fit), IEEE Std 952 customary units, 1-sigma\n"
        )
        source = export.source or "live recording"
        handle.write(f"# source: {source}; {export.samples} samples at {export.rate_hz:g} Hz\n")
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for row in coefficient_rows(export):
            writer.writerow({k: "" if v is None else v for k, v in row.items()})


def write_json(path: str | Path, export: CoefficientExport) -> None:
    """Coefficients as JSON: ``{"mode", "source", "rate_hz", "samples", "settings", "notes", "gyros"}``."""
    document = {
        "mode": export.mode,
        "source": export.source,
        "rate_hz": export.rate_hz,
        "samples": export.samples,
        "settings": export.settings,
        "notes": list(export.notes),
        "gyros": [
            {
                "name": name,
                "terms": terms.to_dict(),
                "ranges_s": {t: list(r) for t, r in export.ranges.get(name, {}).items()}
                if export.mode == "range"
                else {},
            }
            for name, terms in export.gyros
        ],
    }
    Path(path).write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")


def _kalibr_value(c: Coefficient, factor: float, key: str, unit: str) -> tuple[str, list[str]]:
    """The YAML value of one Kalibr key and the comment lines that explain it."""
    symbol = "N" if key == "gyroscope_noise_density" else "K"
    if c.value is not None:
        si = c.value * factor
        return f"{si:.6e}", [f"#   {symbol} = {c.value:.6g} ± {c.sigma:.2g} {c.unit} -> {si:.6e} {unit}"]
    if c.upper_bound is not None:
        si = c.upper_bound * factor
        return f"{si:.6e}", [
            f"#   {symbol} not identified: its 2-sigma upper bound {c.upper_bound:.6g} {c.unit} is used "
            f"-> {si:.6e} {unit}"
        ]
    return "null", [f"#   {symbol} not identified and no bound: fill in {key} by hand"]


def kalibr_yaml(name: str, terms: NoiseTerms, rate_hz: float, mode: str) -> str:
    """A Kalibr-style ``imu.yaml`` for one gyro, the conversion from IEEE units written as comments."""
    nd, nd_notes = _kalibr_value(
        terms.angle_random_walk, KALIBR_NOISE_DENSITY_FACTOR, "gyroscope_noise_density", "rad/s/sqrt(Hz)"
    )
    rw, rw_notes = _kalibr_value(
        terms.rate_random_walk, KALIBR_RANDOM_WALK_FACTOR, "gyroscope_random_walk", "rad/s^2/sqrt(Hz)"
    )
    lines = [
        f"# Kalibr-style IMU noise model of {name}, from the vgyro Allan analysis ({mode} fit)",
        "# gyroscope_noise_density [rad/s/sqrt(Hz)] = N [deg/h^0.5] * pi/180 / 60",
        *nd_notes,
        "# gyroscope_random_walk [rad/s^2/sqrt(Hz)] = K [deg/h^1.5] * pi/180 / 3600^1.5",
        *rw_notes,
        "# accelerometer_noise_density and accelerometer_random_walk are not measured by vgyro",
        "# (gyroscopes only): add them before using this file with Kalibr.",
        "rostopic: /imu0",
        f"update_rate: {rate_hz:g}  # Hz",
        f"gyroscope_noise_density: {nd}  # rad/s/sqrt(Hz)",
        f"gyroscope_random_walk: {rw}  # rad/s^2/sqrt(Hz)",
    ]
    return "\n".join(lines) + "\n"


def write_kalibr_yaml(path: str | Path, export: CoefficientExport, gyro: str) -> None:
    """Write :func:`kalibr_yaml` of ``gyro`` to ``path``."""
    terms = dict(export.gyros).get(gyro)
    if terms is None:
        raise DataError(f"{path}: no gyro named {gyro!r} to export")
    Path(path).write_text(kalibr_yaml(gyro, terms, export.rate_hz, export.mode), encoding="utf-8")


def _export_svg(item, path: str | Path) -> None:
    """Render ``item``'s part of its scene into an SVG drawing.

    Qt's own generator, not pyqtgraph's ``SVGExporter``: pyqtgraph 0.14's exporter fails on the
    closed paths the confidence bands make (``ValueError`` in ``correctCoordinates``, pyqtgraph
    issue #3495).
    """
    source = item.sceneBoundingRect()
    generator = QSvgGenerator()
    generator.setFileName(str(path))
    generator.setSize(source.size().toSize())
    generator.setViewBox(QRectF(0, 0, source.width(), source.height()))
    generator.setTitle("vgyro Allan deviation")
    painter = QPainter(generator)
    try:
        painter.fillRect(QRectF(0, 0, source.width(), source.height()), QColor("white"))
        item.scene().render(painter, QRectF(0, 0, source.width(), source.height()), source)
    finally:
        painter.end()
    if not Path(path).is_file():
        raise OSError(f"the SVG generator wrote nothing to {path}")


def export_plot(item, path: str | Path, width_px: int = 1600) -> None:
    """Save a pyqtgraph item (a plot or a whole layout) as PNG (``width_px`` wide) or SVG, by suffix."""
    suffix = Path(path).suffix.lower()
    if suffix == ".svg":
        _export_svg(item, path)
    elif suffix == ".png":
        exporter = exporters.ImageExporter(item)
        exporter.parameters()["width"] = width_px
        exporter.parameters()["background"] = QColor("white")
        exporter.export(str(path))
        if not Path(path).is_file():
            raise OSError(f"the image could not be saved to {path}")
    else:
        raise DataError(f"{path}: a plot is saved as .png or .svg, not {suffix or 'no suffix'}")


def export_file(path: str | Path, export: CoefficientExport, gyro: str, plot_item) -> None:
    """Write whatever ``path``'s suffix asks for: .csv, .json, .yaml, .png or .svg."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        write_csv(path, export)
    elif suffix == ".json":
        write_json(path, export)
    elif suffix in (".yaml", ".yml"):
        write_kalibr_yaml(path, export, gyro)
    else:
        export_plot(plot_item, path)
