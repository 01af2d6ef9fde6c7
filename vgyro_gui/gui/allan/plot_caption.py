"""The words an exported Allan plot carries (PNG, SVG): a title, the record and the coefficients.

An image travels without the program: a slide, a report, an e-mail. So the exported plot says what
it shows (:class:`Caption`): the title (the deviation and the fit mode), the record (the file, its
samples, rate and span, and what of it was analysed) and each gyro's coefficients as the table shows
them, digits from their 1-sigma or a 2-sigma bound (:func:`vgyro_gui.io.results.format_coefficient`)
in IEEE Std 952 customary units, with their export flags (:mod:`vgyro_gui.core.flags`: bound,
doubtful, stuck or clipped samples, motion) and a ⚠ where the table has one, its warning written out
under the coefficients. Qt-free: :mod:`.export` draws it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vgyro_gui.core.flags import coefficient_flags, flags_text, gyro_flags
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.io.results import format_coefficient

#: the fit modes as the title says them
MODE_TITLE = {"range": "slope fits over the ranges shown", "joint": "joint fit of every term"}


@dataclass(frozen=True)
class Caption:
    """What an exported plot says: ``title``, ``record`` (one line), ``coefficients`` (one line per
    gyro) and ``warnings`` (one line per ⚠ cell, ``"⚠ gyro1 Q: ..."``)."""

    title: str
    record: str
    coefficients: tuple[str, ...]
    warnings: tuple[str, ...]

    def lines(self) -> tuple[str, ...]:
        """Every line under the title, in order."""
        return (self.record, *self.coefficients, *self.warnings)


def record_text(recording, analysis, detail: str) -> str:
    """``"bench.csv: 18,000 samples x 3 gyros at 100 Hz (180 s); analysed: whole recording, 18,000
    samples"`` (``detail``: what of the record was analysed, ``AnalysisRequest.describe``)."""
    name = "live recording" if recording is None or recording.path is None else Path(recording.path).name
    span = ""
    if recording is not None:
        seconds = float(recording.t[-1] - recording.t[0]) if recording.samples > 1 else 0.0
        span = (
            f"{recording.samples:,} samples x {recording.n_gyros} gyros at {recording.rate_hz:g} Hz "
            f"({seconds:.4g} s); "
        )
    return f"{name}: {span}analysed: {detail}, {analysis.samples:,} samples at {analysis.rate_hz:g} Hz"


def coefficient_text(term: str, coefficient, flags: tuple[str, ...], warned: bool) -> str:
    """``"N 0.413 ± 0.014 deg/h^0.5"``, ``"K ≤ 691 (2σ bound) deg/h^1.5 [bound]"``, ``"B —"``, with ⚠
    when ``warned``."""
    info = TERM_INFO[term]
    shown = format_coefficient(coefficient)
    unit = "" if shown == "—" else f" {info.unit}"
    marks = f" [{flags_text(flags)}]" if flags else ""
    return f"{info.symbol} {shown}{unit}{marks}{' ⚠' if warned else ''}"


def plot_caption(recording, analysis, mode: str, payload, warnings, detail: str, drawn: str) -> Caption:
    """The :class:`Caption` of an Allan plot.

    ``payload``: ``((name, NoiseTerms), ...)`` as the table shows them; ``warnings(name, term)``: the
    table's warning of a cell (None without); ``drawn``: what the plot draws ("Allan deviation").
    """
    quality = analysis.quality
    index = {g.name: i for i, g in enumerate(analysis.gyros)}
    lines, warned = [], []
    for name, terms in payload:
        own = gyro_flags(quality, index[name]) if name in index else ()
        cells = []
        for term in TERMS:
            warning = warnings(name, term)
            cells.append(
                coefficient_text(term, terms[term], coefficient_flags(terms[term], own), bool(warning))
            )
            if warning:
                warned.append(f"⚠ {name} {TERM_INFO[term].symbol}: {warning}")
        lines.append(f"{name}: {';  '.join(cells)}")
    gyros = f"{len(payload)} gyro{'' if len(payload) == 1 else 's'}"
    title = f"vgyro: {drawn} of {gyros}; IEEE Std 952 terms from {MODE_TITLE[mode]} (±1σ)"
    return Caption(title, record_text(recording, analysis, detail), tuple(lines), tuple(warned))
