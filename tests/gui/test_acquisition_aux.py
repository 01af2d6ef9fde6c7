"""The Acquisition tab plots a board's other channels on request: the accelerometers of the MIMU4444
frame description, in m/s², from their own ring buffer; back to the gyros with the markers kept."""

from __future__ import annotations

import numpy as np
import pytest
from mimu_decode import SPEC
from test_acquisition_tab import acquisition_threads, tab  # noqa: F401 (the fixture)

from vgyro_gui.acquisition.aux_channels import G
from vgyro_gui.acquisition.live_session import SourceChoice


def test_the_accelerometers_are_plotted_on_request_in_their_units(qtbot, tab):  # noqa: F811
    assert not tab.kind_box.isVisibleTo(tab)  # gyros only (the built-in format): no choice
    assert tab.connect_source(SourceChoice(None, rate_hz=100.0, frame_spec=str(SPEC)))
    assert tab.kind_box.isVisibleTo(tab)
    assert [tab.kind_box.itemText(i) for i in range(tab.kind_box.count())] == ["Gyros", "Accelerometers"]
    qtbot.waitUntil(lambda: len(tab.history) >= 50, timeout=10000)
    tab.add_marker("M1")
    tab.show_kind("acc")
    assert tab.kind_box.currentText() == "Accelerometers" and tab.plots.units == "m/s²"
    assert tab.plots.names[:3] == ["acc1_x", "acc1_y", "acc1_z"] and len(tab.plots.names) == 24
    assert tab.channel_picker.text() == "Channels 24/24"
    assert tab.plots.plots[0].getAxis("left").labelUnits == "m/s²"
    qtbot.waitUntil(lambda: len(tab.aux_history) >= 50, timeout=10000)
    tab.plots.refresh()
    by_name = dict(zip(tab.plots.names, tab.plots.curves))
    _, z = by_name["acc3_z"].getOriginalDataset()
    _, x = by_name["acc3_x"].getOriginalDataset()
    assert np.median(z) == pytest.approx(G, abs=0.1) and abs(np.median(x)) < 0.1  # a board at rest
    common = min(len(tab.aux_history), len(tab.history))  # the same frames, the same times
    np.testing.assert_array_equal(tab.aux_history.t[:common], tab.history.t[:common])
    assert [label for _, label in tab.plots.markers] == ["M1"]
    tab.channel_picker.set_selected([2])  # one accelerometer alone: its own plot, named
    assert tab.plots.columns == [2] and tab.plots.plots[0].getAxis("left").labelText == "acc1_z"
    tab.show_kind("gyro")
    assert tab.plots.units == "deg/s" and tab.plots.names[0] == "gyro1_x"
    assert [label for _, label in tab.plots.markers] == ["M1"]
    assert len(tab.status_panel.gyro_labels) == 24  # the statistics stay the gyros'
    tab.disconnect_source()
    assert acquisition_threads() == []
