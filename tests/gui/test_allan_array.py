"""The Allan tab's array summary (#29 item 4): N, B and K of every IMU on each board axis, their
spread and correlation, for an array description the user loads; a bad description is one line."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab

from vgyro_gui.gui.allan.array_panel import spread_text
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
    n = int(600 * RATE_HZ)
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
