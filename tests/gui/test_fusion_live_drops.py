"""Live fusion carries on across dropped frames: they become NaN rows the filters predict over."""

from __future__ import annotations

import numpy as np
import pytest
from fusion_helpers import RUN_TIMEOUT_MS, drawn_points, fused_tab

from vgyro_gui.core.kalman.filter import StreamingFilter
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator

RATE_HZ = 100.0


def _filters_predict_over_nan() -> bool:
    """Whether core.kalman's StreamingFilter takes NaN rows (issue 18); before it, it refuses them."""
    from vgyro_gui.core.fusion.models import conventional_model

    eye = np.eye(2)
    try:
        StreamingFilter(conventional_model(eye * 1e-8, eye * 1e-4, 1e-6, 0.01)).update(
            np.full((1, 2), np.nan)
        )
    except ValueError:
        return False
    return True


@pytest.mark.skipif(not _filters_predict_over_nan(), reason="needs the NaN-aware StreamingFilter (issue 18)")
def test_live_fusion_predicts_over_dropped_frames(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    try:
        tab.live_toggle.setChecked(True)
        sim = ArraySimulator(PAPER_PRESET, RATE_HZ, seed=8)
        frames = sim.next_block(600)
        keep = np.ones(600, dtype=bool)
        keep[200:230] = False  # 0.3 s lost inside a block
        keep[300:310] = False  # and 0.1 s lost between two blocks
        t = np.arange(600) / RATE_HZ
        for start in range(0, 600, 50):
            rows = np.flatnonzero(keep[start : start + 50]) + start
            tab.feed_live(t[rows], frames[rows], RATE_HZ)
        qtbot.waitUntil(lambda: tab.live.samples_fused == 600, timeout=RUN_TIMEOUT_MS)
        qtbot.waitUntil(lambda: drawn_points(tab.live.curves["vg2"]) == 600, timeout=5000)  # the redraw
        x, y = tab.live.curves["vg2"].getOriginalDataset()
        np.testing.assert_allclose(x, t, atol=1e-12)  # the grid, gaps included
        z = np.where(keep[:, None], frames, np.nan)
        np.testing.assert_allclose(y, StreamingFilter(tab.last_run.vg2_model).update(z)[:, -1], rtol=1e-9)
        assert np.isfinite(y[keep]).all()
    finally:
        tab.shutdown()
