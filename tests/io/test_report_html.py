"""The characterisation report: every number and note of the analysis in its text, self-contained, A4,
one report comparing several recordings; and its figure's log-log geometry."""

from __future__ import annotations

import re
from datetime import UTC, datetime
from html.parser import HTMLParser

import numpy as np
import pytest

from tests.faulty_recording import NAMES, RATE, faulty_rates
from vgyro_gui import __version__
from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.characterisation import characterise
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.report_html import report_html, write_report
from vgyro_gui.io.report_plot import HEIGHT, WIDTH, PlotCurve, allan_svg
from vgyro_gui.io.results import format_coefficient
from vgyro_gui.io.writer import write_recording

CREATED = datetime(2026, 12, 24, 7, 30, tzinfo=UTC)


class Page(HTMLParser):
    """The page's text (outside <style>) and its tables as rows of cell texts."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.parts: list[str] = []
        self.tables: list[list[list[str]]] = []
        self._skip = False
        self._cell: list[str] | None = None
        self.feed(text)
        self.text = " ".join(" ".join(self.parts).split())

    def handle_starttag(self, tag, attrs):
        if tag in ("style", "svg"):
            self._skip = True
        elif tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("style", "svg"):
            self._skip = False
        elif tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append(" ".join("".join(self._cell).split()))
            self._cell = None

    def handle_data(self, data):
        if self._skip:
            return
        self.parts.append(data)
        if self._cell is not None:
            self._cell.append(data)

    def table_after(self, heading_cells: list[str]) -> list[list[str]]:
        """The first table whose header row starts with ``heading_cells``."""
        return next(t for t in self.tables if t and t[0][: len(heading_cells)] == heading_cells)


def _odd(path):
    t, x = faulty_rates()
    write_recording(path, t, x, names=NAMES, rate_hz=RATE)
    return path


def _item(path):
    recording = load_recording(path)
    return characterise(str(path), recording, analyze_recording(recording, AnalysisSettings()))


@pytest.fixture(scope="module")
def odd(tmp_path_factory):
    return _item(_odd(tmp_path_factory.mktemp("report") / "odd.csv"))


@pytest.fixture(scope="module")
def page(odd):
    return Page(report_html([odd], "deg/s", CREATED))


def test_every_note_version_and_date_are_in_the_text(odd, page):
    assert len(odd.analysis.notes) >= 5  # spike, stuck, motion, gaps, poor fits
    for note in odd.analysis.notes:
        assert " ".join(note.split()) in page.text
    assert f"vgyro {__version__}" in page.text and "2026-12-24 07:30 UTC" in page.text
    assert odd.source in page.text


def test_the_coefficient_table_has_every_coefficient_and_flag(odd, page):
    rows = page.table_after(["gyro", "Q (deg)"])
    assert rows[0] == [
        "gyro",
        "Q (deg)",
        "N (deg/h^0.5)",
        "B (deg/h)",
        "K (deg/h^1.5)",
        "R (deg/h^2)",
        "Tc (s)",
        "flags",
    ]
    for g, flags, row in zip(odd.analysis.gyros, odd.flags, rows[1:]):
        expected = [format_coefficient(g.joint.terms[t]) for t in TERMS] + [
            format_coefficient(g.joint.output_filter)
        ]
        assert row[0] == g.name and row[1:7] == expected
        assert flags.doubtful and flags.rejected  # every fit of this record is rejected
        assert row[7] == "⚠ " + "; ".join(flags.words()) and row[7].startswith("⚠ fit rejected")
    assert "stuck/clipped samples" in rows[3][7] and "stuck/clipped" not in rows[1][7]


def test_the_record_says_span_samples_gaps_spikes_stuck_and_motion(odd, page):
    record = dict(next(t for t in page.tables if t and t[0] == ["file", odd.source]))
    assert record["samples used"] == "7,900"
    assert record["span analysed"].startswith("80 s") and "8,000 samples" in record["span analysed"]
    assert record["gaps"] == "1 (100 samples missing, longest 1 s)"
    assert record["spikes"] == "1 (kept)"
    assert record["stuck or clipped"] == "gyro3: 40 stuck, 0 clipped"
    f = odd.facts
    assert (
        f.motion_stretches == 1
        and record["motion"] == f"1 stretch, {f.motion_s:.6g} s in all (analysed as noise)"
    )
    assert record["time"] == f"t = 0 to {f.t_last_s:.6g} s" and record["sample rate"] == "100 Hz"


def test_the_settings_are_all_there(odd, page):
    settings = dict(page.table_after(["tau grid shown"]))
    assert len(settings) == len(odd.analysis.settings.to_dict())
    assert settings["tau grid shown"] == "octave" and settings["joint fit's tau range set (s)"] == "automatic"


def test_every_allan_point_joint_fit_range_fit_and_correlation_is_in_the_tables(odd, page):
    allan = [t for t in page.tables if t and t[0][:2] == ["τ (s)", "ADEV (deg/s)"]]
    assert len(allan) == 3
    for g, table in zip(odd.analysis.gyros, allan):
        a = g.allan
        got = np.array([[float(c) for c in row] for row in table[1:]])
        want = np.column_stack([a.tau, a.adev, a.lo, a.hi, a.n])
        np.testing.assert_allclose(got, want, rtol=6e-5)
    joint = page.table_after(["gyro", "τ fitted (s)"])
    for g, row in zip(odd.analysis.gyros, joint[1:]):
        j = g.joint
        assert row[1] == f"{j.tau[0]:.4g} to {j.tau[-1]:.4g}"
        assert float(row[2]) == pytest.approx(j.chi2, rel=1e-3) and int(row[3]) == j.dof
        assert row[4] == f"{j.p_value:.3g} (rejected)" and float(row[5]) == pytest.approx(j.scale, rel=1e-2)
    fits = [(g.name, f) for g in odd.analysis.gyros for f in g.range_fits]
    ranges = page.table_after(["gyro", "term", "τ range (s)"])[1:]
    assert len(ranges) == len(fits) > 0
    for (name, f), row in zip(fits, ranges):
        assert row[0] == name and row[3] == f"{format_coefficient(f.coefficient)} {f.coefficient.unit}"
    corr = page.table_after(["", "gyro1", "gyro2", "gyro3"])[1:]
    np.testing.assert_allclose([[float(c) for c in r[1:]] for r in corr], odd.analysis.correlation, rtol=1e-3)


def test_the_report_is_self_contained_and_a4(odd, tmp_path):
    path = tmp_path / "r.html"
    write_report(path, [odd], "deg/h", CREATED)
    text = path.read_text(encoding="utf-8")
    assert "@page { size: A4;" in text
    assert not re.search(r"<(script|link|img|iframe)\b", text)
    assert not re.search(r"(src|href)\s*=", text) and "http://www.w3.org/2000/svg" in text
    assert re.findall(r"url\(([^)]*)\)", text) == ["#recording0"] * 1  # the figure's own clip path
    assert "ADEV (deg/h)" in text and text.count("<svg class='plot'") + text.count('class="plot"') == 1


def test_rad_per_s_shows_si_coefficients(odd):
    rows = Page(report_html([odd], "rad/s", CREATED)).table_after(["gyro"])
    assert rows[0][1:6] == ["Q (rad)", "N (rad/s^0.5)", "B (rad/s)", "K (rad/s^1.5)", "R (rad/s^2)"]


def test_several_recordings_are_compared_in_one_report(odd, tmp_path):
    x = simulate_array(PAPER_PRESET, 4000, RATE, seed=8)
    other = tmp_path / "again" / "odd.csv"  # same name, another folder: told apart by the path
    other.parent.mkdir()
    write_recording(other, np.arange(4000) / RATE, x, names=("gyro1", "gyro2", "gyro3"), rate_hz=RATE)
    plain = _item(other)
    text = report_html([odd, plain], "deg/s", CREATED)
    page = Page(text)
    rows = page.table_after(["recording", "gyro"])[1:]
    assert [(r[0], r[1]) for r in rows] == [(i.source, f"gyro{k}") for i in (odd, plain) for k in (1, 2, 3)]
    assert rows[3][2:8] == [format_coefficient(plain.analysis.gyros[0].joint.terms[t]) for t in TERMS] + ["—"]
    assert "Noise characterisation of 2 recordings" in page.text
    assert text.count("<section class='recording page'>") == 2
    compared = text[text.index('id="compared"') : text.index("</svg>", text.index('id="compared"'))]
    strokes = re.findall(
        r'<polyline [^>]*stroke="(#[0-9A-Fa-f]{6})" stroke-width="[^"]*"( stroke-dasharray="([^"]*)")?',
        compared,
    )
    assert len(strokes) == 6
    assert len({s[0] for s in strokes[:3]}) == 1 and strokes[0][0] != strokes[3][0]  # a colour per recording
    assert [s[2] for s in strokes[:3]] == [s[2] for s in strokes[3:]] and len(
        {s[2] for s in strokes[:3]}
    ) == 3


def test_the_figure_is_log_log():
    tau = np.array([0.01, 0.1, 1.0, 10.0, 100.0])
    curve = PlotCurve("white", tau, 0.1 / np.sqrt(tau), None, None, "#000000")
    svg = allan_svg([curve], "ADEV (deg/s)", "t")
    points = re.search(r'<polyline points="([^"]*)"', svg).group(1)
    xy = np.array([[float(v) for v in p.split(",")] for p in points.split()])
    assert np.all((xy[:, 0] > 0) & (xy[:, 0] < WIDTH) & (xy[:, 1] > 0) & (xy[:, 1] < HEIGHT))
    dx, dy = np.diff(xy[:, 0]), np.diff(xy[:, 1])
    np.testing.assert_allclose(dx, dx[0], atol=0.15)  # equal steps per decade
    np.testing.assert_allclose(dy, dy[0], atol=0.15)  # a straight line: slope -1/2 on log-log
    ticks = re.findall(r'text-anchor="middle">([^<]+)</text>', svg)
    assert ticks[:5] == ["0.01", "0.1", "1", "10", "100"]
