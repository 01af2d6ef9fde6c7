"""An edge of the analysed range dropped onto an operator marker's line on the drift plot snaps to
the marker's time (within SNAP_PX screen pixels); farther, it stays where it was dropped."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, shown_tab

from vgyro_gui.gui.allan.drift_marks import SNAP_PX, snapped
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

RATE_HZ = 20.0


def _marked(tmp_path):
    rng = np.random.default_rng(3)
    t = np.arange(int(300 * RATE_HZ)) / RATE_HZ
    path = tmp_path / "marked.csv"
    sidecar = {
        "vgyro_sidecar": 1,
        "markers": [{"label": "door", "t": 100.0}, {"label": "heater", "t": 200.0}],
    }
    write_recording(path, t, rng.normal(0, 0.05, (t.size, 2)), ["g1", "g2"], rate_hz=RATE_HZ, sidecar=sidecar)
    return load_recording(path)


def _drop(qtbot, tab, lo, hi):
    """Drop the range's edges at ``lo``, ``hi`` [s], as a finished drag does, and wait for the analysis."""
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        tab.controls.range_region.setRegion((lo, hi))


def test_edges_dropped_near_the_marker_lines_land_on_the_markers(qtbot, tmp_path):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, _marked(tmp_path))
        per_px = tab.controls.drift.getViewBox().viewPixelSize()[0]
        assert 0 < per_px < 5.0  # 300 s across the side panel's few hundred pixels
        _drop(qtbot, tab, 100.0 + 3 * per_px, 200.0 - 0.6 * SNAP_PX * per_px)
        assert tab.workspace.allan.settings.sample_range == (100.0, 200.0)  # exactly the markers' times
        assert tab.controls.sample_range() == (100.0, 200.0)
        assert tab.analysis.samples == pytest.approx(100 * RATE_HZ, abs=1)
        assert tab.controls.markers.currentText().startswith("door → heater")  # the stretch it is
        far = 100.0 + 3 * SNAP_PX * per_px
        _drop(qtbot, tab, far, 250.0)
        lo, hi = tab.workspace.allan.settings.sample_range
        assert lo == pytest.approx(far) and hi == pytest.approx(250.0)
        assert tab.controls.markers.currentIndex() == -1  # no stretch between markers: none named


def test_snapping_moves_each_edge_to_its_nearest_marker_and_never_closes_the_range():
    assert snapped((99.5, 201.0), (100.0, 200.0), 1.0) == (100.0, 200.0)
    assert snapped((97.0, 201.0), (100.0, 200.0), 1.0) == (97.0, 200.0)  # 3 s off: stays
    assert snapped((99.8, 100.5), (100.0,), 1.0) == (100.0, 100.5)  # one marker: the nearer edge only
    assert snapped((10.0, 20.0), (), 1.0) == (10.0, 20.0)
