"""The workspace hands the Allan tab's noise terms to the Fusion tab, and analyses each recording once."""

from __future__ import annotations

import math

import pytest
from fusion_helpers import RUN_TIMEOUT_MS

from vgyro_gui.core.noise.fit import fit_range
from vgyro_gui.gui import analysis_service

N, K = "angle_random_walk", "rate_random_walk"


def settled(window) -> bool:
    allan, fusion = window.allan_tab, window.fusion_tab
    return (
        allan.analysis is not None
        and not allan.runner.running
        and not allan.fit_panel.fitter.running
        and fusion.last_run is not None
        and not fusion.running
    )


@pytest.fixture
def counted(monkeypatch):
    """Every analysis the GUI runs, counted (the real function runs)."""
    calls = []
    real = analysis_service.analyze_recording

    def counting(recording, settings, progress=None, cores=None):
        calls.append(recording.samples)
        return real(recording, settings, progress, cores)

    monkeypatch.setattr(analysis_service, "analyze_recording", counting)
    return calls


def test_one_analysis_per_opened_recording(qtbot, main_window, counted):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    # the Allan tab drew it, the Fusion tab fused with its terms: one analysis for both
    assert counted == [18_000] and w.workspace.analyses == 1
    w.show_tab("fusion")
    w.show_tab("allan")
    w.allan_tab.analyse()  # same recording, same settings: the stored analysis is drawn again
    assert counted == [18_000]
    w.open_sample()  # opened again: a new recording, analysed once more
    qtbot.waitUntil(lambda: len(counted) == 2 and settled(w), timeout=RUN_TIMEOUT_MS)
    assert counted == [18_000, 18_000]


def test_a_moved_fit_range_reaches_the_fusion_with_its_source(qtbot, main_window):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    panel, fusion = w.allan_tab.fit_panel, w.fusion_tab
    panel.set_active_gyro("gyro1")
    with qtbot.waitSignal(w.allan_tab.noise_terms_changed, timeout=RUN_TIMEOUT_MS):
        panel.set_region(N, 0.05, 5.0)
    qtbot.waitUntil(lambda: not panel.fitter.running, timeout=RUN_TIMEOUT_MS)
    r = panel.tau_range(N, "gyro1")
    expected = fit_range(w.allan_tab.analysis.gyros[0].allan, N, r.tau_min, r.tau_max).coefficient.value
    assert r.tau_min == pytest.approx(0.05) and r.tau_max == pytest.approx(5.0)
    # the Fusion tab shows the core's value for that range, and where it came from
    assert float(fusion.params.terms_table.item(0, 0).text()) == pytest.approx(expected, rel=1e-3)
    assert fusion.params.terms_source.text().startswith("From the Allan tab's slope fits")
    assert "Run to apply" in fusion.status.text()
    with qtbot.waitSignal(fusion.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        fusion.run()
    used = blocker.args[0].terms[0]
    assert used.N_deg_rh == expected and used.sources["N"] == "fit"


def test_joint_fit_and_edited_terms_reach_the_fusion(qtbot, main_window):
    w = main_window
    w.open_sample()
    qtbot.waitUntil(lambda: settled(w), timeout=RUN_TIMEOUT_MS)
    fusion = w.fusion_tab
    with qtbot.waitSignal(w.allan_tab.noise_terms_changed, timeout=RUN_TIMEOUT_MS):
        w.allan_tab.fit_panel.set_mode("joint")
    joint = [g.joint.terms for g in w.allan_tab.analysis.gyros]
    assert fusion.params.terms_source.text().startswith("From the Allan tab's joint fit")
    with qtbot.waitSignal(fusion.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        fusion.run()
    run = blocker.args[0]
    assert [t.N_deg_rh for t in run.terms] == [j.angle_random_walk.value for j in joint]
    assert [t.K_deg_h15 for t in run.terms] == [
        j.rate_random_walk.value if j.rate_random_walk.value is not None else j.rate_random_walk.upper_bound
        for j in joint
    ]
    # an edited value is used as typed and marked as such
    fusion.params.terms_table.item(1, 0).setText("0.42")
    with qtbot.waitSignal(fusion.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        fusion.run()
    edited = blocker.args[0].terms[1]
    assert edited.N_deg_rh == 0.42 and edited.sources["N"] == "edited"
    assert math.isfinite(blocker.args[0].ratio)
