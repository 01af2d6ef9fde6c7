"""The Fusion tab on an array board (issue 29): the channel picker grouped by IMU with each gyro's
board axis, the board fused per axis in the worker (the core's numbers, side by side), the axis
selector, IMUs left out by unticking, Cancel, and a run dropped when the recording changes."""

from __future__ import annotations

import numpy as np
import pytest
from board_helpers import board_recording, published_terms, write_description
from fusion_helpers import RUN_TIMEOUT_MS
from PySide6.QtCore import Qt

from vgyro_gui.core.array.fusion import ChannelNoise, fuse_board
from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.gui.fusion.board_table import axis_column
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.gui.widgets.channel_picker import ChannelPicker, board_groups
from vgyro_gui.io.array_description import read_array_description


@pytest.fixture
def tab(qtbot, tmp_path):
    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 800)
    tab.show()
    tab.set_board_file(write_description(tmp_path))
    yield tab
    tab.shutdown()


def _open(qtbot, tab, rec):
    tab.workspace.set_noise_terms(published_terms(rec))
    with qtbot.waitSignal(tab.board_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.set_recording(rec)
    return blocker.args[0]


def test_the_picker_groups_a_board_by_imu_with_each_gyros_board_axis(qtbot, tmp_path):
    board = read_array_description(write_description(tmp_path))
    names = [f"g{i}_{a}" for i in (1, 2, 3, 4) for a in "xyz"] + ["temp"]
    picker = ChannelPicker("Channels")
    qtbot.addWidget(picker)
    picker.set_names(names, selected=[0, 4, 12])
    picker.set_groups(*board_groups(board, names))
    texts = [picker.list.item(i).text() for i in range(picker.list.count())]
    assert texts[0] == "IMU 1  (map x,y,z)" and texts[4] == "IMU 2  (map -y,-x,-z)"
    # an upside-down IMU's y is the board's -x, its z the board's -z; a channel of no IMU under "other"
    assert texts[5:8] == ["g2_x  → board −y", "g2_y  → board −x", "g2_z  → board −z"]
    assert texts[-2:] == ["other", "temp"]
    assert not picker.list.item(0).flags() & Qt.ItemIsUserCheckable  # a heading is no channel
    # the API is the channels', as without groups: names, ticks, indices
    assert picker.names == names and picker.selected() == [0, 4, 12] and picker.text() == "Channels 3/13"
    picker.set_selected([1, 2])
    assert picker.selected() == [1, 2] and picker.indices_of(["g1_z", "temp"]) == [2, 12]
    picker.filter.setText("g2")
    picker._set_visible_checked(True)
    assert picker.selected() == [1, 2, 3, 4, 5]


def test_the_board_is_fused_per_axis_with_the_cores_numbers_side_by_side(qtbot, tab):
    rec = board_recording()
    axes = _open(qtbot, tab, rec)
    assert [a.axis for a in axes] == ["x", "y", "z"]
    assert axes[2].result.names == ("g1_z", "-g2_z", "g3_z", "-g4_z")  # the bottom IMUs negated
    assert axes[0].result.names == ("g1_x", "-g2_y", "g3_x", "-g4_y")
    # exactly what the core gives for the same input, terms and options
    board = read_array_description(tab.state.board.source)
    noise = ChannelNoise(rec.names, tab.state.terms, None)
    expected = fuse_board(fusion_input(rec), board, tab.state.settings.options(), noise)
    for got, want in zip(axes, expected):
        np.testing.assert_allclose([got.result.vg1_std, got.result.vg2_std],
                                   [want.result.vg1_std, want.result.vg2_std], rtol=1e-9)  # fmt: skip
    shown = tab.results.board.shown_rows()
    columns = [axis_column(a) for a in axes]
    assert shown == [list(row) for row in zip(*columns)]
    assert tab.results.tables.isTabVisible(2) and tab.results.tables.currentIndex() == 2
    assert shown[3][0].endswith(("lower", "higher", "equal")) and "1×" not in " ".join(shown[3])
    # the axis selector shows that axis's fusion in full: plots, 1σ tables, the workspace's result
    assert tab.last_run is axes[0].result
    tab.axis_combo.setCurrentIndex(2)
    assert tab.last_run is axes[2].result
    assert [row[0] for row in tab.results.shown_table()][:4] == list(axes[2].result.names)
    assert "4 of 4 IMUs" in tab.board_label.text()
    # the tab's picker offers the board's gyros grouped by IMU
    assert tab.channels.list.item(4).text() == "IMU 2  (map -y,-x,-z)" and tab.channels.names == list(
        rec.names
    )


def test_unticking_a_gyro_leaves_its_imu_out(qtbot, tab):
    rec = board_recording()
    _open(qtbot, tab, rec)
    picker = tab.channels
    with qtbot.waitSignal(tab.board_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        picker.set_selected([i for i in range(12) if i != rec.names.index("g3_y")])
    assert [len(a.result.names) for a in blocker.args[0]] == [3, 3, 3]
    assert "g3_z" not in blocker.args[0][2].result.names and "3 of 4 IMUs" in tab.board_label.text()
    # no board: the gyros as they are, ticks kept, the picker's list plain again
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as single:
        tab.state.set_board(None)
    assert len(single.args[0].names) == 11 and not tab.channels.grouped and tab.board_axes == ()
    assert tab.board_label.text().startswith("No board") and not tab.axis_combo.isVisible()


def test_cancel_stops_a_board_run_and_a_new_recording_drops_one(qtbot, tab):
    rec = board_recording()
    _open(qtbot, tab, rec)
    with qtbot.waitSignal(tab._runner.cancelled, timeout=RUN_TIMEOUT_MS):
        tab.run()
        assert tab.cancel_button.isEnabled()
        tab.cancel_button.click()
    assert tab.status.text().startswith("Cancelled")
    tab.run()
    other = board_recording(seed=5)  # opened while the board runs: the old run's axes never show
    tab.set_recording(other)
    assert tab.board_axes == () and not tab.results.tables.isTabVisible(2)
    qtbot.waitUntil(lambda: not tab.running, timeout=RUN_TIMEOUT_MS)
    assert all(a.result.samples == other.samples for a in tab.board_axes)


def test_a_recording_without_the_boards_channels_is_fused_as_it_is(qtbot, tab):
    from fusion_helpers import sample_recording

    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.workspace.set_noise_terms(published_terms(rec := sample_recording()))
        tab.params.samples_preset.setCurrentText("6,000 (paper Fig. 7)")
        tab.set_recording(rec)
    assert tab.board is None and "not this recording's channels" in tab.board_label.text()
    assert tab.last_run.names == rec.names and not tab.results.tables.isTabVisible(2)


def test_vgyro_gui_refuses_a_bad_array_description_before_the_window_opens(tmp_path, capsys, monkeypatch):
    from vgyro_gui.cli import main

    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    bad = write_description(tmp_path, maps=("x,y,z", "x,x,z"))  # not a rotation
    assert main(["gui", "--array", str(bad), "--quit-after", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "imus[1].map" in err and "\n" not in err
