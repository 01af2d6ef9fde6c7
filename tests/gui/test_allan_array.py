"""The Allan tab's array summary (#29 item 4): N, B and K of every IMU on each board axis, their
spread and correlation, for an array description the user loads; a bad description is one line."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab
from PySide6.QtWidgets import QLabel, QTabWidget

from vgyro_gui.core.recording import Recording
from vgyro_gui.gui.allan.array_panel import spread_text
from vgyro_gui.gui.allan.tab import AllanTab
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

RATE_HZ = 50.0
#: white noise of IMU i's gyros, deg/s: IMU 3 twice as noisy as IMU 1
SIGMAS = (0.02, 0.03, 0.04)
DESCRIPTION = """
[[imus]]
name = "top"
gyros = ["gyro1_x", "gyro1_y", "gyro1_z"]
map = "x,y,z"
[[imus]]
name = "bottom"
gyros = ["gyro2_x", "gyro2_y", "gyro2_z"]
map = "-y,-x,-z"
[[imus]]
name = "side"
gyros = ["gyro3_x", "gyro3_y", "gyro3_z"]
map = "x,y,z"
"""


@pytest.fixture
def board_files(tmp_path):
    rng = np.random.default_rng(3)
    n = int(300 * RATE_HZ)
    gyros = np.column_stack([rng.normal(0.0, s, n) for s in SIGMAS for _axis in "xyz"])
    names = [f"gyro{i}_{a}" for i in (1, 2, 3) for a in "xyz"]
    write_recording(tmp_path / "board.csv", np.arange(n) / RATE_HZ, gyros, names, rate_hz=RATE_HZ)
    (tmp_path / "board.toml").write_text(DESCRIPTION)
    (tmp_path / "bad.toml").write_text(DESCRIPTION.replace('"-y,-x,-z"', '"x,x,z"'))
    return tmp_path


def test_a_loaded_description_shows_each_imus_terms_per_axis(qtbot, board_files):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(board_files / "board.csv"))
        panel = tab.array_panel
        assert not panel.plot.isVisible()
        with qtbot.waitSignal(panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            panel.load_description(board_files / "board.toml")
        assert panel.plot.isVisible() and "3 IMUs" in panel.source.text()
        assert [s.axis for s in panel.summaries] == ["x", "y", "z"]
        truth = [s * 60 / np.sqrt(RATE_HZ) for s in SIGMAS]  # N, deg/h^0.5
        for s in panel.summaries:
            n = s.spreads[0]
            assert n.term == "angle_random_walk" and n.values == pytest.approx(truth, rel=0.1)
            assert n.minimum == min(n.values) and n.maximum == max(n.values)
            assert s.correlation.shape == (3, 3) and abs(s.mean_correlation) < 0.05  # independent IMUs
        assert panel.summaries[0].channels.labels[1] == "-gyro2_y"  # the bottom IMU's x is its -y
        drawn = panel.term_plots["angle_random_walk"].listDataItems()
        assert len(drawn) == 3 and all(len(item.xData) == 3 for item in drawn)
        assert panel.spread.text().count("\n") == 3 and "z: N" in panel.spread.text()
        assert spread_text(panel.summaries).splitlines()[0].startswith("x: N ")


def test_a_bad_description_is_one_line_and_a_new_recording_forgets_the_board(qtbot, board_files):
    with shown_tab(qtbot) as tab:
        errors = []
        tab.error.connect(errors.append)
        analyse(qtbot, tab, load_recording(board_files / "board.csv"))
        tab.array_panel.load_description(board_files / "bad.toml")
        assert len(errors) == 1 and "bad.toml" in errors[0] and "\n" not in errors[0]
        assert tab.workspace.allan.board is None
        with qtbot.waitSignal(tab.array_panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            tab.array_panel.load_description(board_files / "board.toml")
        analyse(qtbot, tab, load_recording(board_files / "board.csv"))
        assert tab.workspace.allan.board is None and not tab.array_panel.plot.isVisible()
        assert tab.array_panel.summaries == ()


MIMU_FORMAT = "spec:Osmium MIMU4444 (8 x MPU-9150)"  # the shipped resources/frames/mimu4444.toml


def _mimu_like(tmp_path, wire_format):
    """A static 24-gyro record named as the MIMU4444's channels, its sidecar naming ``wire_format``."""
    rng = np.random.default_rng(5)
    n = int(40 * 62.5)
    names = [f"gyro{i}_{a}" for i in range(1, 9) for a in "xyz"]
    path = tmp_path / "mimu.csv"
    sidecar = {"vgyro_sidecar": 1, "wire_format": wire_format, "markers": []}
    write_recording(
        path, np.arange(n) / 62.5, rng.normal(0, 0.05, (n, 24)), names, rate_hz=62.5, sidecar=sidecar
    )
    return load_recording(path)


def test_a_recording_made_with_a_frame_description_with_imus_shows_its_summary(qtbot, tmp_path):
    with shown_tab(qtbot) as tab:
        with qtbot.waitSignal(tab.array_panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            tab.set_recording(_mimu_like(tmp_path, MIMU_FORMAT))
        assert len(tab.workspace.allan.board.imus) == 8 and "mimu4444.toml" in tab.array_panel.source.text()
        summaries = tab.array_panel.summaries
        assert [len(s.spreads[0].values) for s in summaries] == [8, 8, 8]
        assert summaries[2].channels.labels[:2] == ("gyro1_z", "-gyro2_z")  # the bottom IMUs upside down


def test_a_built_in_format_brings_no_board_and_a_live_stream_brings_its_own(qtbot, tmp_path):
    from vgyro_gui.workspace.board_source import board_of_format, board_of_recording
    from vgyro_gui.workspace.live_state import LiveSource

    assert board_of_recording(_mimu_like(tmp_path, "ascii")) == (None, "") == board_of_format("binary")
    with shown_tab(qtbot) as tab:
        tab.follow.setChecked(True)
        tab.workspace.live.set_source(LiveSource("simulated array", MIMU_FORMAT, 62.5))
        rng = np.random.default_rng(1)
        stream = Recording(
            None, np.arange(2500) / 62.5, rng.normal(0, 0.05, (2500, 3)), ("g1", "g2", "g3"), 62.5
        )
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.workspace.live.set_recording(stream)
        assert len(tab.workspace.allan.board.imus) == 8  # the stream's frame description's board
        qtbot.waitUntil(
            lambda: "Array summary:" in tab.array_panel.spread.text(), timeout=ANALYSIS_TIMEOUT_MS
        )
        assert "gyro1_x" in tab.array_panel.spread.text()  # its channels are not this stream's: said


def test_24_gyros_at_1024_by_600_keep_the_plot_and_scroll_the_table(qtbot, tmp_path):
    from vgyro_gui.gui.allan.tab import PLOT_MIN_HEIGHT

    with shown_tab(qtbot) as tab:
        tab.resize(1024, 600)
        analyse(qtbot, tab, _mimu_like(tmp_path, "ascii"))
        assert tab.plot.height() >= PLOT_MIN_HEIGHT
        assert not tab.plot.legend.isVisible()  # 24 entries over the curves: the Show row names them
        box = tab._table_box
        assert box.height() < tab.fit_panel.table.height() and box.verticalScrollBar().maximum() > 0


def test_the_summary_of_a_tab_not_shown_waits_for_the_tab(qtbot, board_files):
    """Behind another tab (the operator watching the live plots), an analysis summarises no board: that
    took the window's cores on each live analysis; the summary comes when the Allan tab shows."""
    tabs = QTabWidget()
    qtbot.addWidget(tabs)
    tabs.resize(1280, 760)
    front, tab = QLabel("the live plots"), AllanTab()
    tabs.addTab(front, "Acquisition")
    tabs.addTab(tab, "Allan")
    tabs.show()
    qtbot.waitExposed(tabs)
    try:
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.set_recording(load_recording(board_files / "board.csv"))
        tab.array_panel.load_description(board_files / "board.toml")
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.analyse()  # analysed again (a live analysis' next one): the board waits still
        qtbot.wait(200)
        panel = tab.array_panel
        assert panel.summaries == () and not panel.runner.running
        with qtbot.waitSignal(panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            tabs.setCurrentIndex(1)
        assert [s.axis for s in panel.summaries] == ["x", "y", "z"]
    finally:
        tab.shutdown()
