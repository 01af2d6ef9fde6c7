"""Export -> Report of the Allan tab: the characterisation report (:mod:`vgyro_gui.io.report_html`,
the same page as ``vgyro analyze --report``) of the recording shown, or of the comparison set.

The report prints what the tab shows, in its mode: the recording open with the fit panel's
coefficients (in range mode its slope fits over the ranges shown, and those ranges; in joint mode the
joint fit, or the joint fit over the range set when it was refitted), each comparison member with
:func:`vgyro_gui.workspace.comparison.shown_terms` (its joint fit, or its slope fits over the
suggested ranges) and the display unit of the tab. :func:`compared` gives the report's items and
their views, which the comparison table (:mod:`.comparison_table`) shows too. Both are of the gyros:
while the tab shows the accelerometers, the open recording's gyros appear with their joint fit.
"""

from __future__ import annotations

from pathlib import Path

from vgyro_gui.core.channel_kinds import GYRO
from vgyro_gui.core.characterisation import Characterised, characterise
from vgyro_gui.errors import DataError
from vgyro_gui.io.report_html import JOINT_METHOD, ShownTerms, write_report
from vgyro_gui.workspace.allan_state import KIND_UNITS
from vgyro_gui.workspace.comparison import shown_ranges, shown_terms

#: how the report names the open recording's terms in range mode, and after a joint refit
RANGE_METHOD = "slope fits over the ranges shown"
REFIT_METHOD = "joint fit over the τ range set"
#: how it names a comparison member's terms in range mode
MEMBER_RANGE_METHOD = "slope fits over the suggested ranges"


def source_of(recording) -> str:
    """The name a recording goes by in the report: its file, or "live recording"."""
    return "live recording" if recording.path is None else str(recording.path)


def primary_view(tab) -> ShownTerms | None:
    """The fit panel's coefficients as a report view; None where they are the analysis' joint fit."""
    panel, analysis = tab.fit_panel, tab.analysis
    payload = dict(panel.payload())
    if set(payload) != {g.name for g in analysis.gyros}:  # the panel is between kinds: not yet these gyros'
        return None
    if panel.mode == "joint":
        if all(payload[g.name] == g.joint.terms for g in analysis.gyros):
            return None
        return ShownTerms(payload, REFIT_METHOD)
    ranges = {
        gyro: {t: (r.tau_min, r.tau_max) for t, r in by_term.items() if r.enabled}
        for gyro, by_term in panel.ranges.items()
        if gyro in payload
    }
    return ShownTerms(payload, RANGE_METHOD, ranges)


def member_view(analysis, mode: str) -> ShownTerms | None:
    """A comparison member's terms in the tab's ``mode`` as a report view (None: its joint fit)."""
    if mode == "joint":
        return None
    return ShownTerms(dict(shown_terms(analysis, mode)), MEMBER_RANGE_METHOD, shown_ranges(analysis, mode))


def report_units(tab) -> str:
    """The display unit of the report and of the comparison, which are of gyros: the tab's, or the
    gyros' first unit while the tab shows the accelerometers."""
    return KIND_UNITS[GYRO.name][0] if tab.showing_accelerometers() else tab.state.settings.units


def compared(tab, members: bool = True) -> tuple[list[Characterised], list[ShownTerms | None]]:
    """The open recording (when analysed) and, with ``members``, each analysed comparison member, as
    report items with their views (in that order: the open recording first)."""
    items: list[Characterised] = []
    views: list[ShownTerms | None] = []
    analysis = tab.workspace.analysis  # the gyros' (the fit panel's only while it shows them)
    if analysis is not None and tab.recording is not None:
        items.append(characterise(source_of(tab.recording), tab.recording, analysis))
        views.append(None if tab.showing_accelerometers() else primary_view(tab))
    if members:
        mode = tab.fit_panel.mode
        for m in tab.workspace.comparison.members:
            if m.analysis is not None:
                items.append(characterise(m.path, m.recording, m.analysis))
                views.append(member_view(m.analysis, mode))
    return items, views


def write_tab_report(tab, path: str | Path, members: bool) -> tuple[str, ...]:
    """Write the report of the tab (with the comparison's members when ``members``) to ``path``;
    the notes for the status line. A DataError when there is nothing analysed or the path is refused."""
    items, views = compared(tab, members)
    if not items:
        raise DataError(f"{path}: no report yet: open a recording and let the analysis finish")
    write_report(path, items, report_units(tab), shown=views)
    methods = sorted({JOINT_METHOD if v is None else v.method for v in views})
    return (f"Report of {len(items)} recording{'s' if len(items) != 1 else ''} ({', '.join(methods)}).",)
