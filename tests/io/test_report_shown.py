"""The report's ``shown=`` override: a view's terms (the Allan tab's range mode) are what it prints,
with their method and ranges; the joint fit's stay the default."""

from __future__ import annotations

from dataclasses import replace
from datetime import UTC, datetime

import numpy as np
import pytest

from tests.io.test_report_html import Page
from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.characterisation import characterise
from vgyro_gui.core.noise.terms import TERMS, Coefficient
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.report_html import ShownTerms, report_html
from vgyro_gui.io.results import format_coefficient
from vgyro_gui.io.writer import write_recording
from vgyro_gui.workspace.comparison import shown_ranges, shown_terms

CREATED = datetime(2026, 12, 24, 9, 0, tzinfo=UTC)


@pytest.fixture(scope="module")
def item(tmp_path_factory):
    path = tmp_path_factory.mktemp("shown") / "rec.csv"
    write_recording(
        path, np.arange(5000) / 100.0, simulate_array(PAPER_PRESET, 5000, 100.0, seed=4), rate_hz=100.0
    )
    recording = load_recording(path)
    return characterise(str(path), recording, analyze_recording(recording, AnalysisSettings()))


def test_range_mode_terms_and_ranges_are_printed(item):
    a = item.analysis
    terms = dict(shown_terms(a, "range"))
    # a term set as a bound by the view (and not by the joint fit) reads as a bound, flagged so
    g1 = a.gyros[0].name
    terms[g1] = replace(terms[g1], rate_ramp=Coefficient(None, None, 0.5, terms[g1].rate_ramp.unit))
    view = ShownTerms(terms, "slope fits over the ranges shown", shown_ranges(a, "range"))
    page = Page(report_html([item], "deg/h", CREATED, shown=[view]))
    rows = page.table_after(["gyro"])[1:]
    assert [r[1:6] for r in rows] == [[format_coefficient(terms[g.name][t]) for t in TERMS] for g in a.gyros]
    assert [r[6] for r in rows] == ["—"] * len(a.gyros)  # Tc is the joint fit's: not a slope fit's
    assert "bound: R" in rows[0][7]
    assert "(slope fits over the ranges shown)" in page.text
    ranges = page.table_after(["gyro", "Q τ range (s)"])[1:]
    expected = shown_ranges(a, "range")
    for row, g in zip(ranges, a.gyros):
        cells = [
            f"{lo:.4g} to {hi:.4g}" for lo, hi in (expected[g.name].get(t, (None, None)) for t in TERMS) if lo
        ]
        assert [c for c in row[1:] if c != "—"] == cells


def test_the_joint_fit_stays_the_default(item):
    joint = Page(report_html([item], "deg/h", CREATED))
    same = Page(report_html([item], "deg/h", CREATED, shown=[None]))
    assert joint.text == same.text and "(joint fit)" in joint.text
    rows = joint.table_after(["gyro"])[1:]
    g = item.analysis.gyros[0]
    assert rows[0][1:7] == [format_coefficient(g.joint.terms[t]) for t in TERMS] + [
        format_coefficient(g.joint.output_filter)
    ]
    with pytest.raises(ValueError, match="2 entries for 1 recordings"):
        report_html([item], "deg/h", CREATED, shown=[None, None])
