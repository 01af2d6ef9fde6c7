"""One recording at a time: opening another (other channel names, another gyro count) while the
Fusion tab fuses the previous one leaves nothing of the previous one on any tab, and no traceback."""

from __future__ import annotations

import sys
import threading

import pytest
from fusion_helpers import RUN_TIMEOUT_MS
from PySide6.QtCore import QtMsgType

from vgyro_gui.commands.simulate import write_simulation
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET
from vgyro_gui.gui.fusion.results import NO_RATIO

SAMPLES = 1000


@pytest.fixture
def tracebacks(monkeypatch):
    """Every exception that reaches sys.excepthook or threading.excepthook (none may)."""
    seen: list[str] = []
    monkeypatch.setattr(sys, "excepthook", lambda kind, value, tb: seen.append(f"{kind.__name__}: {value}"))
    monkeypatch.setattr(threading, "excepthook", lambda args: seen.append(f"thread: {args.exc_value!r}"))
    return seen


@pytest.fixture
def recordings(tmp_path):
    """Three files: 3 gyros (gyro1..3), 3 gyros named x, y, z, 24 gyros (gyro1..24)."""
    files = []
    for seed, (name, noises, names) in enumerate(
        (
            ("three.csv", PAPER_PRESET, None),
            ("xyz.csv", PAPER_PRESET, ("x", "y", "z")),
            ("many.csv", PAPER_PRESET * 8, None),
        )  # fmt: skip
    ):
        write_simulation(tmp_path / name, "paper", SAMPLES, 100.0, seed, noises=noises, names=names)
        files.append(tmp_path / name)
    return files


def table_rows(table) -> list[str]:
    return [table.verticalHeaderItem(r).text() for r in range(table.rowCount())]


def assert_only(window, names: list[str], finished: bool) -> None:
    """Every tab shows the recording of gyros ``names`` and nothing of another one."""
    fusion, allan = window.fusion_tab, window.allan_tab
    terms, rho = table_rows(fusion.params.terms_table), table_rows(fusion.params.rho_table)
    assert terms in ([], names) and rho in ([], names)
    assert [t.name for t in fusion.state.terms] in ([], names)
    assert set(allan.plot.curve_names()) <= set(names)
    combo = allan.fit_panel.gyro_combo
    assert [combo.itemText(i) for i in range(combo.count())] in ([], names)
    assert allan.fit_panel.table.rowCount() in (0, len(names))
    result = window.workspace.fusion_result
    if not finished:
        assert result is None or list(result.names) == names
        return
    assert terms == names and rho == names and list(result.names) == names
    assert list(fusion.last_run.names) == names and fusion.results.table.rowCount() > 0
    assert sorted(allan.plot.curve_names()) == sorted(names)
    assert fusion.status.text().startswith("Done.")


def test_every_tab_shows_only_the_current_recording(qtbot, qtlog, main_window, recordings, tracebacks):
    w = main_window
    w.show_tab("fusion")
    stored = []  # each fusion result stored, with the recording open when it was
    w.workspace.fusion_changed.connect(lambda r: stored.append((r, w.workspace.recording)))
    w.workspace.fusion.set(dynamic=False)  # a quicker run; the switch is what is tested
    for k, path in enumerate(recordings):
        w.open_file(str(path))
        qtbot.waitUntil(lambda p=path: w.recording is not None and w.recording.path == p, timeout=20_000)
        names = list(w.recording.names)
        assert len(names) == (24 if k == 2 else 3)
        # at once: nothing of the previous recording (its rows, 1σ, curves) is shown
        assert_only(w, names, finished=False)
        assert w.fusion_tab.results.ratio_label.text() == NO_RATIO
        assert w.fusion_tab.results.table.rowCount() == 0
        if k < 2:  # the next file opens while this one is being fused
            qtbot.waitUntil(lambda: w.fusion_tab.running, timeout=RUN_TIMEOUT_MS)
            assert_only(w, names, finished=False)
    qtbot.waitUntil(lambda: w.workspace.fusion_result is not None, timeout=RUN_TIMEOUT_MS)
    assert_only(w, [f"gyro{i}" for i in range(1, 25)], finished=True)
    for result, recording in stored:  # an old run's result never lands on a newer recording
        assert result is None or tuple(result.names) == tuple(recording.names)
    assert w.error_dialog is None
    assert tracebacks == []
    assert not [m.message for m in qtlog.records if m.type in (QtMsgType.QtCriticalMsg, QtMsgType.QtFatalMsg)]


def test_an_analysis_of_a_recording_closed_since_is_dropped(qtbot, recordings):
    from vgyro_gui.gui.analysis_service import AnalysisService
    from vgyro_gui.io.loader import load_recording
    from vgyro_gui.workspace.model import Workspace
    from vgyro_gui.workspace.selection import AnalysisRequest

    ws = Workspace()
    service = AnalysisService(ws)
    first, second = (load_recording(p) for p in recordings[:2])
    ws.set_recording(first)
    seen = []
    ws.analysis_changed.connect(seen.append)
    with qtbot.waitSignal(service.running_changed, timeout=RUN_TIMEOUT_MS, check_params_cb=lambda r: not r):
        assert service.request(first, AnalysisRequest())
        ws.set_recording(second)  # while the first one's analysis runs
    qtbot.wait(100)  # (its finished signal follows running_changed)
    service.shutdown()
    assert seen == [] and ws.analysis is None
