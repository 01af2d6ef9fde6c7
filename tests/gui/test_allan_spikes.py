"""The Allan tab with spikes and gaps: marks on the drift plot, the notes, the Remove spikes box."""

from __future__ import annotations

import numpy as np
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab

from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.io.gaps import find_gaps


def test_spikes_are_marked_and_removed_on_request_across_gaps(qtbot):
    data = simulate_array([GyroNoise(N=0.356, B=2.0)] * 2, 20_000, 100.0, seed=6)
    data[[3_000, 9_000, 15_000], 0] += 30.0
    keep = np.ones(20_000, dtype=bool)
    keep[12_000:12_100] = False  # 1 s of frames lost
    t = np.flatnonzero(keep) / 100.0
    recording = Recording(None, t, data[keep], ("a", "b"), 100.0, gaps=find_gaps(t))
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, recording)
        kept = tab.analysis
        assert kept.samples == 19_900 and kept.quality.gaps == 1  # every sample, across the gap
        spikes = kept.quality.spikes
        # the three injected (this seed's noise also has one 5.07-sigma sample: 1 in 40,000 cells)
        assert {30.0, 90.0, 150.0} <= set(kept.quality.spike_t[spikes.gyros == 0].round(6).tolist())
        assert tab.controls.spike_marks.count == spikes.count <= 4
        status = tab.status.text()
        assert f"{spikes.count} spikes" in status and "kept as recorded" in status and "1 gap" in status
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.controls.despike.setChecked(True)
        removed = tab.analysis
        assert removed.settings.despike and "removed as gaps" in tab.status.text()
        n_kept, n_removed = (a.gyros[0].allan.adev[0] for a in (kept, removed))
        assert n_removed < 0.5 * n_kept  # 30 deg/s spikes dominate the short-tau ADEV as recorded
        np.testing.assert_array_equal(removed.gyros[1].allan.adev, kept.gyros[1].allan.adev)
