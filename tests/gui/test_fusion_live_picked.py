"""Live fusion of the gyros picked for the run: a stream of all the recording's gyros is fused on the
picked ones (in the run's order), without pausing; a stream of another device is paused with why."""

from __future__ import annotations

import numpy as np
from fusion_helpers import RUN_TIMEOUT_MS, drawn_points, quick_tab

from vgyro_gui.core.kalman.filter import StreamingFilter
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.gui.fusion.tab import FusionTab

RATE_HZ = 100.0


def quick_picked_run(qtbot) -> FusionTab:
    """A FusionTab that ran on a short part of the sample recording, then on its gyros 1 and 3."""
    tab, rec = quick_tab(qtbot)
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.channels.set_selected([2, 0])
    assert tab.last_run.names == (rec.names[0], rec.names[2])
    return tab


def test_live_fusion_runs_on_the_gyros_picked(qtbot):
    tab = quick_picked_run(qtbot)
    try:
        tab.live_toggle.setChecked(True)
        assert "on the 2 gyros of the run (of 3)" in tab.status.text()
        sim = ArraySimulator(PAPER_PRESET, RATE_HZ, seed=5)
        blocks = []
        for k in range(20):  # the Acquisition tab's snapshots: every gyro of the stream
            block = sim.next_block(25)
            blocks.append(block)
            tab.feed_live((25 * k + np.arange(25)) / RATE_HZ, block, RATE_HZ)
        qtbot.waitUntil(lambda: tab.live.samples_fused == 500, timeout=RUN_TIMEOUT_MS)
        assert "paused" not in tab.status.text()
        z = np.concatenate(blocks)[:, [0, 2]]  # the picked gyros, in the run's order
        expected = StreamingFilter(tab.last_run.vg1_model).update(z)[:, -1]
        qtbot.waitUntil(lambda: drawn_points(tab.live.curves["vg1"]) == 500, timeout=5000)
        np.testing.assert_allclose(tab.live.curves["vg1"].getOriginalDataset()[1], expected, rtol=1e-9)
        np.testing.assert_allclose(tab.live.curves["mean"].getOriginalDataset()[1], z.mean(axis=1))

        tab.feed_live(np.arange(10) / RATE_HZ + 10.0, np.zeros((10, 24)), RATE_HZ)  # another device
        assert "paused" in tab.status.text() and "24 gyros" in tab.status.text()
        assert "of 3" in tab.status.text()
        assert tab.live.samples_fused == 500
    finally:
        tab.shutdown()
