"""Live fusion: blocks from the simulated array go through both filters and the live plot updates."""

from __future__ import annotations

import time

import numpy as np
from fusion_helpers import RUN_TIMEOUT_MS, fused_tab

from vgyro_gui.core.kalman.filter import StreamingFilter
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator
from vgyro_gui.gui.fusion.live import REDRAW_MS

RATE_HZ = 100.0


def test_live_fusion_updates_when_fed_blocks(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    try:
        sim = ArraySimulator(PAPER_PRESET, RATE_HZ, seed=8)
        tab.feed_live(np.arange(10) / RATE_HZ, sim.next_block(10), RATE_HZ)  # off: ignored
        assert tab.live.samples_fused == 0
        tab.live_toggle.setChecked(True)
        assert tab.plots.currentWidget() is tab.live
        blocks, times = [], []
        for _ in range(40):  # 40 blocks of 25 frames, as the acquisition tab's 30 Hz snapshots would
            t = sim.samples_done / RATE_HZ + np.arange(25) / RATE_HZ
            block = sim.next_block(25)
            blocks.append(block)
            times.append(t)
            tab.feed_live(t, block, RATE_HZ)
        qtbot.waitUntil(lambda: tab.live.samples_fused == 1000, timeout=RUN_TIMEOUT_MS)
        qtbot.waitUntil(lambda: "1,000 samples fused" in tab.live.stats.text(), timeout=5000)
        redraws = tab.live.redraws
        assert 1 <= redraws <= 40  # redrawn by the timer, not once per block
        # the live outputs are the streaming filters of the latest run's models over the same frames
        z = np.concatenate(blocks)
        r = tab.last_run
        expected_vg2 = StreamingFilter(r.vg2_model).update(z)[:, -1]
        drawn = tab.live.curves["vg2"]
        x, y = drawn.getOriginalDataset()
        np.testing.assert_allclose(y, expected_vg2, rtol=1e-9, atol=1e-15)
        np.testing.assert_array_equal(x, np.concatenate(times))
        # more data: the window moves on and the plot follows
        tab.feed_live(10.0 + np.arange(50) / RATE_HZ, sim.next_block(50), RATE_HZ)
        qtbot.waitUntil(lambda: tab.live.redraws > redraws, timeout=5000)
        assert tab.live.samples_fused == 1050
    finally:
        tab.shutdown()


def test_a_stream_at_another_rate_is_refused_with_a_reason(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    try:
        tab.live_toggle.setChecked(True)
        sim = ArraySimulator(PAPER_PRESET, 200.0, seed=3)
        tab.feed_live(np.arange(20) / 200.0, sim.next_block(20), 200.0)
        assert "200 Hz" in tab.status.text() and "100 Hz" in tab.status.text()
        assert tab.live.samples_fused == 0
    finally:
        tab.shutdown()


def test_the_hidden_live_page_fuses_on_but_draws_only_once_shown(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    try:
        tab.live_toggle.setChecked(True)
        sim = ArraySimulator(PAPER_PRESET, RATE_HZ, seed=9)
        tab.plots.setCurrentIndex(0)  # another page: the live one hidden
        assert not tab.live.isVisible()
        redraws = tab.live.redraws
        tab.feed_live(np.arange(500) / RATE_HZ, sim.next_block(500), RATE_HZ)
        qtbot.waitUntil(lambda: tab.live.samples_fused == 500, timeout=RUN_TIMEOUT_MS)
        qtbot.wait(300)  # six of the live timer's periods
        assert tab.live.redraws == redraws  # fused, not drawn
        tab.plots.setCurrentWidget(tab.live)
        qtbot.waitUntil(lambda: "500 samples fused" in tab.live.stats.text(), timeout=5000)
        x, _ = tab.live.curves["vg2"].getOriginalDataset()
        assert len(x) == 500
    finally:
        tab.shutdown()


def test_the_filter_thread_takes_a_redraw_period_s_blocks_at_once(qtbot, monkeypatch):
    """The reader hands a block every 10 ms; filtering each alone cost 4x at 1 kHz x 24 gyros (a
    filter's cost per call is mostly fixed), so a pass takes what came in one redraw period."""
    passes: list[int] = []

    class CountedFilter(StreamingFilter):
        def update(self, block):
            passes.append(len(block))
            return super().update(block)

    monkeypatch.setattr("vgyro_gui.gui.fusion.live.StreamingFilter", CountedFilter)
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    try:
        tab.live_toggle.setChecked(True)
        sim = ArraySimulator(PAPER_PRESET, RATE_HZ, seed=10)

        def feed_one() -> None:
            tab.feed_live(np.array([sim.samples_done / RATE_HZ]), sim.next_block(1), RATE_HZ)

        started = time.monotonic()
        for _ in range(60):  # a frame every 10 ms (or more: the event loop's waits are not exact)
            qtbot.wait(10)
            feed_one()
        qtbot.waitUntil(lambda: tab.live.samples_fused == 60, timeout=RUN_TIMEOUT_MS)
        periods = (time.monotonic() - started) / (REDRAW_MS / 1000)
        vg1_passes = len(passes) // 2
        assert vg1_passes <= periods + 2  # one pass a period at most (and the first); a pass a frame: 60
        assert sum(passes) == 2 * 60
    finally:
        tab.shutdown()
