"""The Fusion tab's "Fuse n/N" picker: the user chooses which gyros to fuse (at least 2)."""

from __future__ import annotations

from fusion_helpers import RUN_TIMEOUT_MS, quick_tab, sample_recording

from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.gui.fusion.channels import only_gyros
from vgyro_gui.gui.widgets.channel_picker import ChannelPicker


def test_only_gyros_narrows_a_fusion_input():
    given = fusion_input(sample_recording())
    two = only_gyros(given, [2, 0])
    assert two.names == (given.names[2], given.names[0]) and two.data.shape == (given.samples, 2)
    assert (two.data[:, 0] == given.data[:, 2]).all() and two.t is given.t
    assert only_gyros(given, range(3)) is given


def test_the_user_fuses_the_gyros_ticked(qtbot):
    tab, rec = quick_tab(qtbot)
    assert tab.channels.text() == "Fuse 3/3" and tab.last_run.names == rec.names
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.channels.set_selected([0, 2])
    assert tab.channels.text() == "Fuse 2/3"
    assert tab.last_run.names == (rec.names[0], rec.names[2]) and len(tab.last_run.single_std) == 2
    tab.shutdown()


def test_the_picker_keeps_its_minimum_and_filters(qtbot):
    picker = ChannelPicker("Fuse", minimum=2)
    qtbot.addWidget(picker)
    picker.set_names([f"gyro{i}_{a}" for i in (1, 2) for a in "xyz"])
    changes = []
    picker.selection_changed.connect(changes.append)
    picker.set_selected([4])
    assert picker.selected() == [0, 1, 4] and changes[-1] == [0, 1, 4]  # never fewer than 2
    picker.filter.setText("_z")
    assert [picker.list.item(i).isHidden() for i in range(6)] == [True, True, False, True, True, False]
    picker.set_selected([0, 1])
    picker._set_visible_checked(True)  # "All" ticks the gyros shown by the filter, keeps the others
    assert picker.selected() == [0, 1, 2, 5] and picker.text() == "Fuse 4/6"
