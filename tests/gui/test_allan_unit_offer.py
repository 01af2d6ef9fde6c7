"""The units plausibility note as a choice: a rad/s file without units gets "Read as rad/s" in the
Allan tab; the click reads it again in rad/s (levels x 57.3) and the offer goes."""

from __future__ import annotations

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

RATE = 100.0


def test_read_as_rad_s_reads_the_file_again_in_rad_s(qtbot, main_window, tmp_path):
    rates = simulate_array(PAPER_PRESET, 20_000, RATE, seed=3)
    path = tmp_path / "bare.csv"
    table = np.column_stack([np.arange(len(rates)) / RATE, np.radians(rates)])
    np.savetxt(path, table, delimiter=",", header="t,g1,g2,g3", comments="", fmt="%.9g")
    main_window.show_tab("allan")
    main_window.open_file(str(path))
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=ANALYSIS_TIMEOUT_MS)
    offer = main_window.allan_tab.unit_offer
    assert offer.isVisible() and [b.text() for b in offer.buttons] == ["Read as rad/s"]
    assert "--units rad/s" in main_window.allan_tab.status.text()
    before = main_window.recording
    offer.buttons[0].click()
    qtbot.waitUntil(lambda: main_window.recording is not before, timeout=10000)
    after = main_window.recording
    assert after.units == "rad/s" and not offer.isVisible()
    assert after.gyros[:100] == pytest.approx(before.gyros[:100] * 180 / np.pi)
    assert main_window.allan_tab.controls.file_format() == ("rad/s", "rate")  # "File holds" follows


def test_a_deg_s_file_and_a_live_recording_get_no_offer(qtbot, main_window):
    main_window.show_tab("allan")
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.workspace.analysis is not None, timeout=ANALYSIS_TIMEOUT_MS)
    offer = main_window.allan_tab.unit_offer
    assert not offer.isVisible() and offer.buttons == []
    offer.show_for(None)
    assert not offer.isVisible()
