"""The characterisation report: one self-contained HTML page of one or several analysed recordings.

``vgyro analyze FILE --report report.html`` (and, for several files, one report comparing them) and
the Allan tab's Export -> Report (``gui.allan.report_export``: the recording shown or its comparison
set) write it with :func:`write_report` from :class:`~vgyro_gui.core.characterisation.Characterised`
items. The CLI prints the joint fit's terms; the tab prints the terms of its mode, given as
:class:`ShownTerms` (``shown=``: in range mode its slope fits and their ranges, which the report lists).

No external asset: the CSS is inline, the figures inline SVG (:mod:`vgyro_gui.io.report_plot`);
``@page`` sets A4 and each recording starts a page when printed.

Contents, in order: the title, the software version and the date; the coefficient table (each
gyro's joint-fit coefficients with 1-sigma, a 2-sigma bound for a term not identified, and its flags,
:class:`~vgyro_gui.core.characterisation.GyroFlags`); with several recordings, their Allan
deviations overlaid (one colour per recording, one dash per gyro); then per recording: the record
(file, span, samples used, gaps, spikes, stuck samples, motion), the settings, every note of the
analysis, its figure (each gyro's Allan deviation, its 68.3 % band and the joint model dashed), the
joint fit (tau range, chi2, p, sigma scale, terms left out), the range fits, the correlation and
the Allan deviation table (tau, deviation, bounds, terms). Rates are shown in the display unit
``units`` (deg/s, deg/h or rad/s; with rad/s the coefficients in SI,
:mod:`vgyro_gui.core.display_units`).
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import cast

import numpy as np

from vgyro_gui import __version__
from vgyro_gui.core.allan.deviation import AllanResult
from vgyro_gui.core.characterisation import Characterised
from vgyro_gui.core.display_units import coefficient_unit, display_coefficient, rate_scale
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, NoiseTerms
from vgyro_gui.core.palette import gyro_colour
from vgyro_gui.io.outputs import check_output, write_output
from vgyro_gui.io.report_plot import DASHES, PlotCurve, allan_svg, line_swatch
from vgyro_gui.io.results import format_coefficient

esc = html.escape

#: the report's style: screen and A4 print
STYLE = """
@page { size: A4; margin: 14mm 13mm 16mm 13mm; }
body { font-family: "DejaVu Sans", Arial, sans-serif; font-size: 9.5pt; color: #222; max-width: 184mm;
  margin: 1.5em auto; line-height: 1.35; }
h1 { font-size: 16pt; margin: 0 0 0.2em; } h2 { font-size: 12.5pt; margin: 1.4em 0 0.4em;
  border-bottom: 1px solid #999; } h3 { font-size: 10.5pt; margin: 1em 0 0.3em; }
.meta { color: #555; margin: 0 0 1em; }
table { border-collapse: collapse; margin: 0.4em 0 0.8em; font-size: 8.3pt; }
td, th { border: 1px solid #ccc; padding: 2px 5px; text-align: right; vertical-align: top; }
th { background: #f0f0f0; } td.text, th.text { text-align: left; }
tr { break-inside: avoid; } thead { display: table-header-group; }
.flag { color: #a33; } .ok { color: #397; }
ul.notes { padding-left: 1.2em; margin: 0.3em 0; } ul.notes li { margin: 0.15em 0; }
figure { margin: 0.5em 0; break-inside: avoid; } svg.plot { width: 100%; height: auto; }
svg.plot text { font-size: 12px; fill: #333; } svg.plot text.axis { font-size: 13px; }
ul.legend { list-style: none; padding: 0; margin: 0.2em 0; display: flex; flex-wrap: wrap;
  font-size: 8pt; } ul.legend li { margin: 0 1em 0.2em 0; white-space: nowrap; }
svg.swatch { vertical-align: middle; margin-right: 0.3em; }
.columns { column-count: 2; column-gap: 6mm; } .keep, .columns > div { break-inside: avoid; }
span.nb { white-space: nowrap; } td.flags { width: 28%; min-width: 36mm; }
section.page { break-before: page; } h2, h3 { break-after: avoid; }
@media print { body { margin: 0; max-width: none; } a { color: inherit; } }
"""


#: how the report names the joint fit's terms
JOINT_METHOD = "joint fit"


@dataclass(frozen=True)
class ShownTerms:
    """Coefficients a view shows, printed in place of the joint fit's (the Allan tab in range mode).

    Attributes
    ----------
    terms : gyro name -> :class:`~vgyro_gui.core.noise.terms.NoiseTerms` (customary units, 1-sigma;
        a term with neither value nor bound: none shown).
    method : how they were found, in words ("slope fits over the ranges shown").
    ranges : gyro name -> term -> ``(tau_min, tau_max)`` [s] of each slope fit shown.
    """

    terms: Mapping[str, NoiseTerms]
    method: str
    ranges: Mapping[str, Mapping[str, tuple[float, float]]] = field(default_factory=dict)


#: per recording, the terms shown instead of the joint fit's (None: the joint fit's)
Shown = Sequence["ShownTerms | None"] | None


def write_report(
    path: str | Path,
    items: Sequence[Characterised],
    units: str = "deg/s",
    created: datetime | None = None,
    shown: Shown = None,
) -> None:
    """Write the report of ``items`` to ``path`` (atomically, never over one of the recordings);
    ``shown`` (one entry per item) prints a view's terms in place of the joint fit's.

    Raises
    ------
    DataError
        A path that cannot be written or is one of the recordings.
    """
    text = report_html(items, units, created, shown)
    check_output(path, force=True, inputs=tuple(i.source for i in items), option="--report")
    write_output(path, lambda handle: handle.write(text), what="report")


def report_html(
    items: Sequence[Characterised], units: str = "deg/s", created: datetime | None = None, shown: Shown = None
) -> str:
    """The report's HTML (see the module docstring); ``created`` defaults to now (UTC); ``shown``
    as :func:`write_report`'s."""
    if not items:
        raise ValueError("a report needs at least one analysed recording")
    views = list(shown) if shown is not None else [None] * len(items)
    if len(views) != len(items):
        raise ValueError(f"shown has {len(views)} entries for {len(items)} recordings")
    methods = ", ".join(dict.fromkeys(JOINT_METHOD if v is None else v.method for v in views))
    created = created or datetime.now(UTC)
    labels = recording_labels(items)
    several = len(items) > 1
    title = f"Noise characterisation of {len(items)} recordings" if several else "Noise characterisation"
    head = (
        f"<h1>{esc(title)}</h1><p class='meta'>"
        + ("" if several else f"{esc(items[0].source)} &middot; ")
        + f"vgyro {esc(__version__)} &middot; {esc(created.strftime('%Y-%m-%d %H:%M %Z').strip())} "
        f"&middot; Allan deviation, IEEE Std 952 noise terms ({esc(methods)})</p>"
    )
    body = [head, "<h2>Coefficients</h2>", coefficient_table(items, labels, units, views)]
    if several:
        figure = _comparison_figure(items, labels, units)
        body.append(f"<div class='keep'><h2>Allan deviations compared</h2>{figure}</div>")
    for k, (item, label, view) in enumerate(zip(items, labels, views)):
        body.append(_recording_section(item, label, units, k, several, view))
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<title>{esc(title)}</title><style>{STYLE}</style></head><body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


def recording_labels(items: Sequence[Characterised]) -> list[str]:
    """Each recording's short name (its file name; the whole source where two share a name): the
    report's and the Allan tab's comparison table's."""
    names = [Path(i.source).name or i.source for i in items]
    return [n if names.count(n) == 1 else i.source for n, i in zip(names, items)]


def coefficient_header(units: str) -> list[str]:
    """The coefficient columns' titles in the display unit ``units``: "Q (deg)" ... and "Tc (s)"."""
    cells = []
    for t in TERMS:
        unit, _ = coefficient_unit(t, units, TERM_INFO[t].unit)
        cells.append(f"{TERM_INFO[t].symbol} ({unit})")
    return [*cells, "Tc (s)"]


def coefficient_texts(terms: NoiseTerms, units: str) -> tuple[str, ...]:
    """The five coefficients' texts in the display unit ``units`` (value ± 1-sigma, a 2-sigma bound,
    or —), as the report's table and the Allan tab's comparison table write them."""
    return tuple(format_coefficient(display_coefficient(t, terms[t], units)) for t in TERMS)


def flag_words(
    item: Characterised, index: int, view: ShownTerms | None = None
) -> tuple[tuple[str, ...], bool]:
    """The flags of gyro ``index`` of ``item`` as phrases, and whether it is doubtful (⚠): the joint
    fit's (:class:`~vgyro_gui.core.characterisation.GyroFlags`), or with ``view`` its terms' bounds
    and the stuck or clipped samples (the joint fit's verdicts are not the slope fits')."""
    flags = item.flags[index]
    if view is None:
        return flags.words(), flags.doubtful
    terms = view.terms[item.analysis.gyros[index].name]
    bounds = [
        TERM_INFO[t].symbol for t in TERMS if terms[t].value is None and terms[t].upper_bound is not None
    ]
    words = (["stuck/clipped samples"] if flags.stuck_clipped else []) + (
        ["bound: " + ", ".join(bounds)] if bounds else []
    )
    return tuple(words), flags.stuck_clipped


def coefficient_row(
    item: Characterised, index: int, units: str, view: ShownTerms | None = None
) -> tuple[tuple[str, ...], tuple[str, ...], bool]:
    """One row of the coefficient table, gyro ``index`` of ``item``: the texts of the five terms and
    of Tc (the joint fit's output filter, s; — for a view's terms), its flag phrases and whether it is
    doubtful (:func:`flag_words`). The Allan tab's comparison table shows the same row."""
    joint = item.analysis.gyros[index].joint
    terms = joint.terms if view is None else view.terms[item.analysis.gyros[index].name]
    tc = format_coefficient(joint.output_filter) if view is None else "—"
    return (*coefficient_texts(terms, units), tc), *flag_words(item, index, view)


def coefficient_table(
    items: Sequence[Characterised],
    labels: Sequence[str],
    units: str,
    views: Sequence[ShownTerms | None] | None = None,
) -> str:
    """Every gyro's coefficients (value ± 1-sigma, ``< bound (2σ)``, or —) and flags, one row each;
    ``views`` (one per item) the terms shown in place of the joint fit's (Tc then: —)."""
    several = len(items) > 1
    head = (["recording"] if several else []) + ["gyro", *coefficient_header(units), "flags"]
    rows = []
    for item, label, view in zip(items, labels, views or [None] * len(items)):
        for j, gyro in enumerate(item.analysis.gyros):
            cells = [f"<td class='text'>{esc(label)}</td>"] if several else []
            cells.append(f"<td class='text'>{esc(gyro.name)}</td>")
            texts, words, doubtful = coefficient_row(item, j, units, view)
            cells += [f"<td>{_breakable(text)}</td>" for text in texts]
            mark = "⚠ " if doubtful else ""
            cls = "flag" if doubtful else ""
            cells.append(
                f"<td class='text flags {cls}'>{esc(mark + '; '.join(words)) if words else '—'}</td>"
            )
            rows.append("<tr>" + "".join(cells) + "</tr>")
    return _table(head, rows, (0, 1, -1) if several else (0, -1)) + (
        "<p class='meta'>1-sigma uncertainties; “&lt; x (2σ)”: a term the data do not resolve, with its "
        "2-sigma upper bound; ⚠: doubtful (fit rejected, model out of the curve's 99.9 % band, or "
        "stuck/clipped samples).</p>"
    )


def _breakable(text: str) -> str:
    """``text`` that may wrap only before its "±" or its "(2σ bound)" (a value, its sigma and the
    words of a bound each stay whole)."""
    for mark in (" ± ", " (2σ"):
        if mark in text:
            a, b = text.split(mark, 1)
            return f"<span class='nb'>{esc(a)}</span> <span class='nb'>{esc(mark.lstrip() + b)}</span>"
    return esc(text)


def _table(head: Sequence[str], rows: Sequence[str], text_columns: Sequence[int] = (0,)) -> str:
    """A table of ``head`` and the ``<tr>`` ``rows``; the columns ``text_columns`` (indices, negative
    from the end) left-aligned."""
    left = {i % len(head) for i in text_columns}
    cells = "".join(f"<th class='{'text' if i in left else ''}'>{esc(h)}</th>" for i, h in enumerate(head))
    return f"<table><thead><tr>{cells}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _pairs(pairs: Sequence[tuple[str, str]]) -> str:
    """A two-column table of (name, value) texts."""
    rows = [f"<tr><td class='text'>{esc(k)}</td><td class='text'>{esc(v)}</td></tr>" for k, v in pairs]
    return f"<table class='keep'><tbody>{''.join(rows)}</tbody></table>"


def _y_label(units: str) -> str:
    return f"Allan deviation ({units})"


def _legend(entries: Sequence[tuple[str, str, str]]) -> str:
    items = "".join(f"<li>{line_swatch(colour, dash)}{esc(label)}</li>" for label, colour, dash in entries)
    return f"<ul class='legend'>{items}</ul>"


def _curve(g, scale: float, label: str, colour: str, dash: str) -> PlotCurve:
    a = g.allan
    return PlotCurve(
        label,
        np.asarray(a.tau),
        np.asarray(a.adev) * scale,
        None if a.lo is None else np.asarray(a.lo) * scale,
        None if a.hi is None else np.asarray(a.hi) * scale,
        colour,
        dash,
    )


def _comparison_figure(items: Sequence[Characterised], labels: Sequence[str], units: str) -> str:
    """All recordings' Allan deviations: recording k in colour k, gyro j with dash j; the legend gives
    the colours (one entry per recording) and the dashes (one per gyro column, its names)."""
    scale = rate_scale(units)
    curves: list[PlotCurve] = []
    by_column: dict[int, list[str]] = {}
    for k, (item, label) in enumerate(zip(items, labels)):
        for j, g in enumerate(item.analysis.gyros):
            curves.append(_curve(g, scale, f"{label}: {g.name}", gyro_colour(k), DASHES[j % len(DASHES)]))
            by_column.setdefault(j, []).append(g.name)
    colours = [(label, gyro_colour(k), "") for k, label in enumerate(labels)]
    dashes = [
        (" / ".join(dict.fromkeys(names)), "#555555", DASHES[j % len(DASHES)])
        for j, names in by_column.items()
    ]
    svg = allan_svg(curves, _y_label(units), "compared")
    return f"<figure>{svg}{_legend(colours)}{_legend(dashes)}</figure>"


def _recording_figure(item: Characterised, units: str, k: int) -> str:
    """One recording's gyros (gyro colours), each with its joint model dashed."""
    scale = rate_scale(units)
    curves, legend = [], []
    for j, g in enumerate(item.analysis.gyros):
        colour = gyro_colour(j)
        curves.append(_curve(g, scale, g.name, colour, ""))
        tau = np.asarray(g.joint.tau)
        model = np.asarray(g.joint.model_adev(tau)) * scale
        curves.append(PlotCurve(f"{g.name} joint model", tau, model, None, None, colour, DASHES[1]))
        legend += [(g.name, colour, ""), (f"{g.name} joint model", colour, DASHES[1])]
    return f"<figure>{allan_svg(curves, _y_label(units), f'recording{k}')}{_legend(legend)}</figure>"


def _record(item: Characterised) -> str:
    f = item.facts
    quality = item.analysis.quality
    gaps = (
        f"{f.gaps:,} ({f.missing_samples:,} samples missing, longest {f.longest_gap_s:.6g} s)"
        if f.gaps
        else "none"
    )
    spikes = f"{f.spikes:,}" + (" (removed as gaps)" if f.spikes_removed else " (kept)" if f.spikes else "")
    stuck = ", ".join(
        f"{g.name}: {fl.stuck_samples:,} stuck, {fl.clipped_samples:,} clipped"
        for g, fl in zip(item.analysis.gyros, item.flags)
        if fl.stuck_clipped
    )
    motion = (
        f"{f.motion_stretches:,} stretch{'es' if f.motion_stretches != 1 else ''}, {f.motion_s:.6g} s in all"
        + (" (left out)" if f.motion_left_out else " (analysed as noise)")
        if f.motion_stretches
        else "none"
    )
    rows = [
        ("file", item.source),
        ("file holds", f"{f.data_type} in {f.units}"),
        ("gyros", ", ".join(item.recording.names)),
        ("time", f"t = {f.t_first_s:.6g} to {f.t_last_s:.6g} s"),
        ("span analysed", f"{f.span_s:.6g} s ({f.span_s / 3600:.4g} h), {f.span_samples:,} samples"),
        ("sample rate", f"{f.rate_hz:.6g} Hz"),
        ("samples used", f"{f.samples_used:,}"),
        ("gaps", gaps),
        ("spikes", spikes),
        ("stuck or clipped", stuck or "none"),
        ("motion", motion),
    ]
    if quality is not None and quality.clock is not None:
        rows.insert(6, ("clock", quality.clock.summary()))
    return _pairs(rows)


#: how the settings read in the report
_SETTING_NAMES = {
    "taus": "tau grid shown",
    "detrend_order": "detrend (polynomial order)",
    "correlation_detrend_order": "detrend before the correlation",
    "joint_fit_taus": "joint fit's tau grid",
    "fit_tau_range_s": "joint fit's tau range set (s)",
    "segment": "gap policy (segment)",
    "despike": "spikes removed (despike)",
}


def _settings(item: Characterised) -> str:
    def text(key: str, v: object) -> str:
        if v is None:
            return "automatic" if key == "fit_tau_range_s" else "none"
        if isinstance(v, list):
            return " to ".join(f"{x:g}" for x in v)
        return str(v)

    settings = item.analysis.settings.to_dict()
    return _pairs([(_SETTING_NAMES.get(k, k), text(k, v)) for k, v in settings.items()])


def _notes(item: Characterised) -> str:
    if not item.analysis.notes:
        return "<p>No notes: nothing to report about the data or the fits.</p>"
    return "<ul class='notes'>" + "".join(f"<li>{esc(n)}</li>" for n in item.analysis.notes) + "</ul>"


def _joint_table(item: Characterised) -> str:
    head = [
        "gyro",
        "τ fitted (s)",
        "χ²",
        "dof",
        "p",
        "σ scale",
        "described τ (s)",
        "bandwidth cut τ (s)",
        "left out",
    ]
    rows = []
    for g in item.analysis.gyros:
        j = g.joint
        lo, hi = j.claimed_tau
        cut = "—" if j.cut is None else f"{j.cut.tau_s:.4g}"
        left = ", ".join(TERM_INFO[t].symbol for t in j.dropped) or "—"
        cells = [
            g.name,
            f"{j.tau[0]:.4g} to {j.tau[-1]:.4g}",
            f"{j.chi2:.4g}",
            str(j.dof),
            ("< 1e-300" if j.p_value == 0 else f"{j.p_value:.3g}") + (" (rejected)" if j.rejected else ""),
            f"{j.scale:.3g}",
            f"{lo:.4g} to {hi:.4g}" if np.isfinite(lo) else "—",
            cut,
            left,
        ]
        rows.append("<tr>" + "".join(f"<td class='text'>{esc(c)}</td>" for c in cells) + "</tr>")
    return _table(head, rows, range(len(head)))


def _range_table(item: Characterised, units: str) -> str:
    rows = []
    for g in item.analysis.gyros:
        for f in g.range_fits:
            c = display_coefficient(f.term, f.coefficient, units)
            cells = [
                g.name,
                f"{TERM_INFO[f.term].symbol} ({f.term.replace('_', ' ')})",
                f"{f.tau_min:.4g} to {f.tau_max:.4g}",
                f"{format_coefficient(c)} {c.unit}",
            ]
            rows.append("<tr>" + "".join(f"<td class='text'>{esc(x)}</td>" for x in cells) + "</tr>")
    if not rows:
        return "<p>No slope suggested a range fit.</p>"
    return _table(["gyro", "term", "τ range (s)", "value ± 1σ"], rows, range(4))


def _correlation(item: Characterised) -> str:
    names = [g.name for g in item.analysis.gyros]
    rows = [
        f"<tr><td class='text'>{esc(n)}</td>" + "".join(f"<td>{v:.4g}</td>" for v in row) + "</tr>"
        for n, row in zip(names, np.asarray(item.analysis.correlation))
    ]
    order = item.analysis.settings.correlation_detrend_order
    table = _table(["", *names], rows)
    text = f"Correlation of the drift between the gyros (detrend order {order}):"
    return f"<div class='keep'><p>{text}</p>{table}</div>"


def _allan_tables(item: Characterised, label: str, units: str) -> str:
    """Each gyro's Allan deviation table, two columns to a page; the title in the first one's block
    (so a page never ends on it)."""
    title = (
        f"<h3>Allan deviation table of {esc(label)} ({esc(item.analysis.settings.taus)} taus, "
        "68.3 % bounds)</h3>"
    )
    scale = rate_scale(units)
    tables: list[str] = []
    for g in item.analysis.gyros:
        a = cast(AllanResult, g.allan)
        rows = []
        for k in range(len(a.tau)):
            lo = "" if a.lo is None else f"{a.lo[k] * scale:.5g}"
            hi = "" if a.hi is None else f"{a.hi[k] * scale:.5g}"
            rows.append(
                f"<tr><td>{a.tau[k]:.5g}</td><td>{a.adev[k] * scale:.5g}</td><td>{lo}</td><td>{hi}</td>"
                f"<td>{int(a.n[k])}</td></tr>"
            )
        head = ["τ (s)", f"ADEV ({units})", "lo", "hi", "terms"]
        tables.append(f"<div>{'' if tables else title}<h3>{esc(g.name)}</h3>{_table(head, rows, ())}</div>")
    return f"<div class='columns'>{''.join(tables)}</div>"


def _shown_ranges(view: ShownTerms | None) -> str:
    """The slope fits' τ ranges of a view, a row per gyro and a column per term (nothing for the joint
    fit's terms)."""
    if view is None:
        return ""
    rows = [
        f"<tr><td class='text'>{esc(gyro)}</td>"
        + "".join(
            f"<td>{f'{ranges[t][0]:.4g} to {ranges[t][1]:.4g}' if t in ranges else '—'}</td>" for t in TERMS
        )
        + "</tr>"
        for gyro, ranges in view.ranges.items()
    ]
    head = ["gyro", *(f"{TERM_INFO[t].symbol} τ range (s)" for t in TERMS)]
    table = _table(head, rows) if rows else "<p>No range ticked.</p>"
    return f"<h3>Coefficients shown: {esc(view.method)}</h3>{table}"


def _recording_section(
    item: Characterised, label: str, units: str, k: int, several: bool, view: ShownTerms | None = None
) -> str:
    heading = f"{k + 1}. {label}" if several else label
    parts = [
        f"<section class='{'recording page' if several else 'recording'}'><h2>{esc(heading)}</h2>",
        "<h3>Record</h3>",
        _record(item),
        "<h3>Settings</h3>",
        _settings(item),
        "<h3>Notes</h3>",
        _notes(item),
        _shown_ranges(view),
        f"<div class='keep'><h3>Allan deviation</h3>{_recording_figure(item, units, k)}</div>",
        "<h3>Joint fit</h3>",
        _joint_table(item),
        "<h3>Range fits over the suggested segments</h3>",
        _range_table(item, units),
        "<h3>Correlation</h3>",
        _correlation(item),
        _allan_tables(item, label, units),
        "</section>",
    ]
    return "\n".join(parts)
