"""The Allan tab's comparison: recordings added and removed, their curves overlaid, the table equal to
each recording's own analysis in both fit modes, Cancel, the report from the GUI, File > Open of
several files, and the session round trip of the set."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab, wait_fits

from tests.io.test_report_html import Page
from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import format_coefficient
from vgyro_gui.io.writer import write_recording
from vgyro_gui.workspace.comparison import shown_terms

RATE = 100.0
SAMPLES = 3000
NAMES = ("gyro1", "gyro2", "gyro3")


def _recordings(folder: Path, n: int, start_seed: int = 1) -> list[Path]:
    """``n`` simulated recordings of three gyros, each of its own noise (scaled by its seed)."""
    paths = []
    for k in range(n):
        x = simulate_array(PAPER_PRESET, SAMPLES, RATE, seed=start_seed + k) * (1.0 + 0.25 * k)
        path = folder / f"imu{start_seed + k}.csv"
        write_recording(path, np.arange(SAMPLES) / RATE, x, names=NAMES, rate_hz=RATE)
        paths.append(path)
    return paths


def _settled(tab, members: int) -> bool:
    panel = tab.comparison
    analysed = [m for m in tab.workspace.comparison.members if m.analysis is not None]
    return not panel.running and len(analysed) == members and not tab.runner.running


def _add(qtbot, tab, paths) -> None:
    tab.comparison.add_files([str(p) for p in paths])
    n = len(tab.workspace.comparison.members) + len(paths)
    qtbot.waitUntil(lambda: _settled(tab, n), timeout=ANALYSIS_TIMEOUT_MS)


def _row_texts(table, row: int) -> list[str]:
    return [table.text(row, c) for c in range(table.columnCount())]


def _own_analysis(path: Path, tab):
    """The member's analysis computed anew, with the settings the tab gave it."""
    recording = load_recording(path)
    return analyze_recording(recording, tab.state.settings.request().settings())


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Three recordings, shared by the tests (none changes them)."""
    return _recordings(tmp_path_factory.mktemp("comparison"), 3)


def test_added_recordings_overlay_their_curves_and_their_own_coefficients(qtbot, files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        with qtbot.waitSignal(tab.workspace.comparison.changed, timeout=ANALYSIS_TIMEOUT_MS):
            tab.comparison.add_files([str(p) for p in files[1:]])
        qtbot.waitUntil(lambda: _settled(tab, 2), timeout=ANALYSIS_TIMEOUT_MS)
        assert tab.showing_comparison()
        panel = tab.comparison
        # one curve per recording and gyro, recording k in its colour, gyro j in its dash
        assert len(panel.plot.curve_names()) == 9
        assert panel.plot.curve_names()[3] == "imu2.csv: gyro1"
        assert panel.plot.curve_color("imu2.csv: gyro1") != panel.plot.curve_color("imu1.csv: gyro1")
        assert panel.plot.curve_item("imu3.csv: gyro2").opts["pen"].dashPattern() != []
        assert panel.legend.entries == ["imu1.csv", "imu2.csv", "imu3.csv", "gyro1", "gyro2", "gyro3"]
        table = panel.table
        assert table.rowCount() == 9
        # range mode (the tab's start): each member's slope fits over its seeded ranges
        assert tab.fit_panel.mode == "range"
        for k, path in enumerate(files[1:], start=1):
            own = dict(shown_terms(_own_analysis(path, tab), "range"))
            for j, gyro in enumerate(NAMES):
                row = _row_texts(table, 3 * k + j)
                assert row[:2] == [path.name, gyro]
                assert row[2:7] == [format_coefficient(own[gyro][t]) for t in TERMS]
        # the open recording's rows are its fit panel's table
        for j, gyro in enumerate(NAMES):
            shown = [format_coefficient(tab.fit_panel.table.coefficient(gyro, t)) for t in TERMS]
            assert _row_texts(table, j)[2:7] == shown
        # joint mode: the joint fits, with Tc
        with qtbot.waitSignal(panel.refreshed, timeout=ANALYSIS_TIMEOUT_MS):
            tab.fit_panel.set_mode("joint")
        for k, path in enumerate(files):
            own = _own_analysis(path, tab)
            for j, g in enumerate(own.gyros):
                row = _row_texts(table, 3 * k + j)
                assert row[2:8] == [format_coefficient(g.joint.terms[t]) for t in TERMS] + [
                    format_coefficient(g.joint.output_filter)
                ]


def test_a_new_analysis_of_the_same_curves_is_drawn_in_their_own_items(qtbot, files):
    """The open recording analysed anew (a live recording's next analysis): the comparison's curves
    take the new data in the items they have (24 gyros' curves and bands were made anew each time);
    a set of other curves is drawn afresh."""
    with shown_tab(qtbot) as tab:
        first = load_recording(files[0])
        analyse(qtbot, tab, first)
        _add(qtbot, tab, files[1:2])
        panel = tab.comparison
        items = [panel.plot.curve_item(name) for name in panel.plot.curve_names()]
        before = panel.plot.curve_item("imu1.csv: gyro1").getData()[1].copy()
        with qtbot.waitSignal(panel.refreshed, timeout=ANALYSIS_TIMEOUT_MS):
            analyse(qtbot, tab, dataclasses.replace(first, gyros=first.gyros * 2.0))
        assert [panel.plot.curve_item(name) for name in panel.plot.curve_names()] == items
        after = panel.plot.curve_item("imu1.csv: gyro1").getData()[1]
        np.testing.assert_allclose(after, before + np.log10(2.0))  # the plot's axes are log10
        assert panel.plot.curve_item("imu2.csv: gyro1").getData()[1] is not None
        _add(qtbot, tab, files[2:])
        assert len(panel.plot.curve_names()) == 9
        assert panel.plot.curve_names()[6] == "imu3.csv: gyro1"


def test_a_recording_leaves_the_set_and_the_open_one_stays(qtbot, files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        _add(qtbot, tab, files[1:])
        panel = tab.comparison
        panel.table.setRangeSelected(_range(3), True)  # imu2's first gyro
        panel.table.setRangeSelected(_range(0), True)  # the open recording: it stays
        panel.remove_selected()
        assert [m.label for m in tab.workspace.comparison.members] == ["imu3.csv"]
        assert len(panel.plot.curve_names()) == 6
        assert panel.table.rowCount() == 6
        assert "stays" in panel.status.text()
        # adding the open recording or a member again adds nothing
        panel.add_files([str(files[0]), str(files[2])])
        assert not panel.running and "Already compared: imu1.csv, imu3.csv" in panel.status.text()


def _range(row: int):
    from PySide6.QtWidgets import QTableWidgetSelectionRange

    return QTableWidgetSelectionRange(row, 0, row, 1)


def test_cancel_stops_the_recordings_being_added(qtbot, files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        panel = tab.comparison
        panel.add_files([str(p) for p in files[1:]])
        assert panel.running and panel.cancel_button.isVisibleTo(tab)
        with qtbot.waitSignal(panel.runner.cancelled, timeout=ANALYSIS_TIMEOUT_MS):
            panel.cancel()
        assert not panel.running
        assert tab.workspace.comparison.members == []
        assert "cancelled" in panel.status.text()


def test_the_report_from_the_gui_holds_every_number_of_the_table(qtbot, files, tmp_path):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        _add(qtbot, tab, files[1:])
        for mode in ("range", "joint"):
            if tab.fit_panel.mode != mode:
                with qtbot.waitSignal(tab.comparison.refreshed, timeout=ANALYSIS_TIMEOUT_MS):
                    tab.fit_panel.set_mode(mode)
            path = tmp_path / f"report_{mode}.html"
            with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
                tab.export_to(path)
            page = Page(path.read_text(encoding="utf-8"))
            rows = page.table_after(["recording", "gyro"])
            table = tab.comparison.table
            assert rows[0] == [table.horizontalHeaderItem(c).text() for c in range(table.columnCount())]
            assert rows[1:] == [_row_texts(table, r) for r in range(table.rowCount())]
            words = "slope fits over the ranges shown" if mode == "range" else "joint fit"
            assert words in page.text
        # the recording page in front: the report of the open recording only
        tab.show_comparison(False)
        single = tmp_path / "single.html"
        with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
            tab.export_to(single)
        assert "imu2.csv" not in single.read_text(encoding="utf-8")


def test_range_mode_report_prints_the_ranges_dragged(qtbot, files, tmp_path):
    """A slope-fit range moved in the tab: the report's terms are the tab's, over the range shown."""
    import math

    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        panel = tab.fit_panel
        panel.set_active_gyro("gyro2")
        with qtbot.waitSignal(tab.noise_terms_changed, timeout=ANALYSIS_TIMEOUT_MS):
            panel.regions["angle_random_walk"].setRegion((math.log10(0.05), math.log10(1.5)))
        wait_fits(qtbot, tab)
        path = tmp_path / "report.html"
        with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
            tab.export_to(path)
        page = Page(path.read_text(encoding="utf-8"))
        rows = page.table_after(["gyro"])[1:]
        shown = [[format_coefficient(panel.table.coefficient(g, t)) for t in TERMS] for g in NAMES]
        assert [r[1:6] for r in rows] == shown
        r = panel.tau_range("angle_random_walk", "gyro2")
        ranges = page.table_after(["gyro", "Q τ range (s)"])
        assert ranges[2][0] == "gyro2" and ranges[2][2] == f"{r.tau_min:.4g} to {r.tau_max:.4g}"


def test_open_several_files_and_the_session_keeps_the_set(qtbot, main_window, new_window, files, tmp_path):
    w = main_window
    w.open_files([str(p) for p in files])
    qtbot.waitUntil(lambda: _settled(w.allan_tab, 2) and w.allan_tab.analysis is not None, timeout=60_000)
    wait_fits(qtbot, w.allan_tab)
    assert Path(w.recording.path).name == "imu1.csv"
    assert w.allan_tab.showing_comparison()
    members = w.workspace.comparison.members
    assert [m.label for m in members] == ["imu2.csv", "imu3.csv"]
    assert w.fusion_tab.workspace.recording is w.recording  # the Fusion tab keeps the one recording
    session = tmp_path / "set.vgyro"
    assert w.sessions.save(session)
    texts = [_row_texts(w.allan_tab.comparison.table, r) for r in range(9)]

    w2 = new_window
    with qtbot.waitSignal(w2.sessions.restored, timeout=60_000):
        w2.open_file(str(session))
    qtbot.waitUntil(lambda: _settled(w2.allan_tab, 2) and w2.allan_tab.analysis is not None, timeout=60_000)
    wait_fits(qtbot, w2.allan_tab)
    restored = w2.workspace.comparison.members
    assert [Path(m.path).resolve() for m in restored] == [Path(m.path).resolve() for m in members]
    assert [m.settings for m in restored] == [m.settings for m in members]
    w2.allan_tab.comparison.refresh()
    assert [_row_texts(w2.allan_tab.comparison.table, r) for r in range(9)] == texts


def test_a_session_whose_member_is_gone_opens_and_says_so(qtbot, main_window, new_window, tmp_path):
    files = _recordings(tmp_path, 2)
    w = main_window
    w.open_files([str(p) for p in files[:2]])
    qtbot.waitUntil(lambda: _settled(w.allan_tab, 1) and w.allan_tab.analysis is not None, timeout=60_000)
    session = tmp_path / "set.vgyro"
    assert w.sessions.save(session)
    files[1].unlink()
    w2 = new_window
    with qtbot.waitSignal(w2.sessions.restored, timeout=60_000):
        w2.open_file(str(session))
    qtbot.waitUntil(
        lambda: w2.error_dialog is not None and "imu2.csv" in w2.error_dialog.text(), timeout=10_000
    )
    assert w2.workspace.comparison.members == []
    assert "Comparison" in w2.error_dialog.text()


def test_a_bad_file_is_one_error_and_the_others_are_added(qtbot, files, tmp_path):
    bad = tmp_path / "notes.csv"
    bad.write_text("this is not a recording\n")
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        errors = []
        tab.error.connect(errors.append)
        tab.comparison.add_files([str(bad), str(files[1])])
        qtbot.waitUntil(lambda: _settled(tab, 1), timeout=ANALYSIS_TIMEOUT_MS)
        assert len(errors) == 1 and "notes.csv" in errors[0] and "\n" not in errors[0]
        assert [m.label for m in tab.workspace.comparison.members] == ["imu2.csv"]


def test_each_recording_keeps_the_settings_it_was_added_with(qtbot, files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        _add(qtbot, tab, files[1:2])
        first = tab.workspace.comparison.members[0]
        kept = first.settings
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.state.set(taus="decade")  # the open recording is analysed again; the member is not
        assert first.settings == kept and first.settings.taus == "octave"
        _add(qtbot, tab, files[2:])
        second = tab.workspace.comparison.members[1]
        assert second.settings.taus == "decade" and second.settings.rate_hz == RATE
        assert len(second.analysis.gyros[0].allan.tau) < len(first.analysis.gyros[0].allan.tau)


def test_opening_a_member_as_the_recording_takes_it_out_of_the_set(qtbot, files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(files[0]))
        _add(qtbot, tab, files[1:])
        analyse(qtbot, tab, load_recording(files[1]))
        assert [m.label for m in tab.workspace.comparison.members] == ["imu3.csv"]
        assert tab.comparison.legend.entries[:2] == ["imu2.csv", "imu3.csv"]
