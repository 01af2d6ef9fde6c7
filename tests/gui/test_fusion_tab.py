"""The Fusion tab on the bundled sample recording: the core's numbers in the table, streaming, cancel."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fusion_helpers import RUN_TIMEOUT_MS, fused_tab, sample_recording

from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.fusion.tradeoff import SWEEP_MAX_SAMPLES
from vgyro_gui.gui.fusion.results import fmt, std_errors, std_text
from vgyro_gui.gui.fusion.tab import ANALYSIS_CANCELLED, FusionTab
from vgyro_gui.workspace.terms import term_set_from


@pytest.fixture
def tab(qtbot):
    tab = fused_tab(qtbot)
    yield tab
    tab.shutdown()


def _significant(text: str) -> int:
    """The significant digits of a cell's number ("0.00067 ⚠": 2)."""
    return len(text.removesuffix(" ⚠").replace(".", "").lstrip("0"))


def test_table_shows_the_numbers_fuse_gives_for_the_same_inputs(tab):
    rec = sample_recording()
    # alone, the tab asks the workspace for the analysis and fuses with its terms as the Allan tab
    # would first show them (slope fits over the seeded ranges, the joint fit where none)
    expected_terms = term_set_from(analyze_recording(rec), "range", recording=rec).terms
    assert tab.workspace.noise_terms.terms == expected_terms
    assert tab.params.terms_source.text().startswith("From the Allan tab's slope fits")
    expected = fuse(rec.gyros, rec.rate_hz, rec.names, FusionOptions(), terms=expected_terms)
    got = tab.last_run
    stds = [*expected.single_std, expected.mean_std, expected.vg1_std, expected.vg2_std]
    # what the user reads is exactly the core's numbers to the digits shown: two of each 1σ's own
    # standard error (that of the unfiltered rows smaller than the VGs', so more digits there)
    table = tab.results.shown_table()
    errors = std_errors(expected)
    assert [row[1].removesuffix(" ⚠") for row in table] == [std_text(s, e) for s, e in zip(stds, errors)]
    assert errors[0] < errors[-1] and _significant(table[0][1]) > _significant(table[-1][1]) == 2
    # a VG's 1σ on too few independent samples for its bandwidth is flagged, with why in its tooltip
    doubtful = [expected.metrics[key].doubtful for key in ("vg1", "vg2")]
    assert [row[1].endswith(" ⚠") for row in table[-2:]] == doubtful and any(doubtful)
    assert "independent samples" in tab.results.table.item(len(table) - 1, 1).toolTip()
    worst = max(expected.metrics[key].std_rel_error for key in ("vg1", "vg2"))
    assert f"⚠ Each 1σ is uncertain by up to ±{worst:.0%} on this record" in tab.results.ratio_note.text()
    assert tab.results.ratio_label.text() == f"VG1 / VG2 = {fmt(expected.ratio, 4)}"
    # the streamed filters differ from run_filter's single call only in the last bits
    assert got.single_std == expected.single_std and got.mean_std == expected.mean_std
    np.testing.assert_allclose([got.vg1_std, got.vg2_std, got.ratio],
                               [expected.vg1_std, expected.vg2_std, expected.ratio], rtol=1e-9)  # fmt: skip
    np.testing.assert_allclose(got.arma.ar + got.arma.ma, expected.arma.ar + expected.arma.ma, rtol=1e-8)
    assert got.omega_std == expected.omega_std
    np.testing.assert_array_equal(got.correlation, expected.correlation)
    assert got.dynamic.vg1_rms == pytest.approx(expected.dynamic.vg1_rms, rel=1e-9)
    assert "stationary ✔" in tab.results.arma_label.text()
    assert tab.params.terms_table.rowCount() == 3 and tab.params.rho_table.columnCount() == 3


def test_results_stream_into_the_plots_while_the_filters_run(qtbot, tab):
    lengths = []
    tab.partial_shown.connect(lambda p: lengths.append((p.stage, p.seen["vg1"], "vg2" in p.seen)))
    drawn = []
    vg1_curve = tab.plots.compare_curves[0]
    vg1_curve.sigPlotChanged.connect(lambda item: drawn.append(0 if item.xData is None else len(item.xData)))
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.run()
    sizes = [n for _, n, _ in lengths]  # VG1 so far, in the order drawn (paced: not every block)
    assert sizes[0] < 18_000 and sizes == sorted(sizes) and sizes[-1] == 18_000
    assert any(stage == "vg2" for stage, _, _ in lengths)
    assert any(0 < n < 18_000 for n in drawn)  # a partial VG1 curve was drawn before the end


def test_cancel_stops_a_run_and_keeps_the_last_result(qtbot, tab):
    previous = tab.last_run
    tab.partial_shown.connect(lambda p: tab.cancel_button.click())
    tab.params.warmup.setValue(20)
    tab.run()
    assert tab.running
    qtbot.waitUntil(lambda: not tab.running, timeout=RUN_TIMEOUT_MS)
    assert tab.last_run is previous
    assert "Cancelled" in tab.status.text()
    assert not tab.cancel_button.isEnabled()


def test_sample_presets_are_clipped_to_the_recording_and_said_so(qtbot, tab):
    tab.params.samples_preset.setCurrentText("90,000 (paper Fig. 9)")
    assert "only 18,000" in tab.params.samples_note.text()
    tab.params.samples_preset.setCurrentText("6,000 (paper Fig. 7)")
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    assert blocker.args[0].samples == 6_000
    assert "1.43 on 6,000" in tab.results.ratio_note.text()


def test_edited_terms_and_correlation_reach_the_filters(qtbot, tab):
    before = tab.last_run
    tab.params.terms_table.item(0, 1).setText("10")  # K of gyro1, deg/h^1.5
    tab.params.rho_table.item(0, 1).setText("0.5")
    assert tab.params.rho_table.item(1, 0).text() == "0.5"  # kept symmetric
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    run = blocker.args[0]
    assert run.correlation_given and run.correlation[1, 0] == 0.5
    assert run.terms[0].K_deg_h15 == 10.0 and run.terms[0].sources["K"] == "edited"
    assert run.vg1_std != before.vg1_std


def test_the_terms_table_writes_numbers_into_the_state_and_refuses_text_that_is_not_one(tab):
    """The state holds the numbers a run uses; the table shows them and writes edits into it."""
    state, cell = tab.state, tab.params.terms_table.item(1, 0)  # N of gyro2
    full = state.terms[1].N_deg_rh
    cell.setText(cell.text())  # the value as shown: the full-precision one stays
    assert state.terms[1].N_deg_rh == full and "N" not in {
        k for k, v in state.terms[1].sources.items() if v == "edited"
    }
    cell.setText("abc")
    assert state.terms[1].N_deg_rh == full and cell.text() == f"{full:.3g}"  # refused, shown again
    assert "Not used: gyro2 N: 'abc' must be a number > 0" in tab.status.text()
    cell.setText("0.25")
    assert state.terms[1].N_deg_rh == 0.25 and state.terms[1].sources["N"] == "edited" and cell.font().bold()
    tab.params.terms_box.button.click()  # Reset
    assert state.terms[1].N_deg_rh == full and not tab.params.terms_table.item(1, 0).font().bold()


def test_a_run_reuses_the_correlation_the_tab_shows_instead_of_computing_it_again(qtbot, tab, monkeypatch):
    from vgyro_gui.core.fusion import pipeline

    calls = []
    real = pipeline.correlation_matrix
    monkeypatch.setattr(pipeline, "correlation_matrix", lambda *a, **k: calls.append(1) or real(*a, **k))
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    run = blocker.args[0]
    assert calls == [] and not run.correlation_given  # the shown one, still "computed from the data"
    np.testing.assert_array_equal(run.correlation, pipeline.fusion_correlation(tab._input.data, 3))
    calls.clear()  # (the line above called it)
    tab.params.detrend.setCurrentIndex(tab.params.detrend.findData(1))  # another detrend: recomputed
    qtbot.waitUntil(lambda: tab._computed_rho[0][2] == 1, timeout=RUN_TIMEOUT_MS)
    assert calls == [1]  # the tab's, to show it
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    assert calls == [1]  # and the run took that one
    linear = pipeline.fusion_correlation(tab._input.data, 1)
    np.testing.assert_array_equal(blocker.args[0].correlation, linear)


def test_terms_of_another_recording_are_shown_as_such_and_not_used(qtbot):
    rec = sample_recording()
    other = replace(rec, gyros=rec.gyros[:6000], t=rec.t[:6000])
    analysis = analyze_recording(other)
    tab = FusionTab()
    qtbot.addWidget(tab)
    try:
        with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
            tab.set_recording(rec)
        before = tab.last_run
        tab.workspace.set_noise_terms(term_set_from(analysis, "joint", recording=other))
        assert "not of this recording: not used" in tab.status.text()
        assert tab.last_run is before and not tab.running
        mine = term_set_from(analysis, "joint", recording=rec)  # claimed for this recording: used
        tab.workspace.set_noise_terms(mine)  # into the tab's state at once
        assert "Run to apply" in tab.status.text() and "joint fit" in tab.params.terms_source.text()
        with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
            tab.run()
        n_used = [t.N_deg_rh for t in blocker.args[0].terms]
        assert n_used == [g.joint.terms.angle_random_walk.value for g in analysis.gyros]
    finally:
        tab.shutdown()


def test_auto_arma_order_reports_the_scores(qtbot, tab):
    tab.params.samples_preset.setCurrentText("6,000 (paper Fig. 7)")
    tab.params.arma_mode.setCurrentText("Automatic, by BIC")
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    r = blocker.args[0]
    assert r.arma_selection == "bic" and len(r.arma_scores) == 11
    assert r.arma_scores[r.arma.order] == r.arma.bic  # the chosen order's own BIC
    assert "order chosen by BIC" in tab.results.arma_label.text()


def test_the_comparison_s_deviations_are_drawn_without_keeping_its_series(qtbot, tab):
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.run()
    r = blocker.args[0]
    assert r.outputs == {} and r.vg1.size == r.vg2.size == r.mean.size == 0  # drawn from the worker's levels
    assert r.fused.shape == (min(r.samples, SWEEP_MAX_SAMPLES), 3)  # what the trade-off sweep reads
    drawn = tab.plots.allan.curve_names()
    for label in ("plain mean, low-passed", "weighted mean, low-passed", "full-model VG (Gauss-Markov)"):
        assert label in drawn


def test_a_cancelled_analysis_is_said_and_run_analyses_again_then_fuses(qtbot):
    tab = FusionTab()
    qtbot.addWidget(tab)
    try:
        with qtbot.waitSignal(tab._analyses.cancelled, timeout=RUN_TIMEOUT_MS):
            tab.set_recording(sample_recording())  # the tab asks for the Allan analysis of its terms
            assert "Waiting for the noise terms" in tab.status.text()
            tab._analyses.cancel()  # as the status bar's Cancel does
        assert tab.status.text() == ANALYSIS_CANCELLED and not tab.running
        with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
            tab.run()
            assert "Analysing the recording again" in tab.status.text() and tab._analyses.running
        assert blocker.args[0].samples == 18_000 and tab.status.text().startswith("Done.")
    finally:
        tab.shutdown()


def test_a_run_whose_tab_is_deleted_ends_quietly(qtbot, capfd):
    """The window closed while a run went on (its partial relay deleted before the next partial): the
    job stops as cancelled, with no "internal error" and no traceback on stderr."""
    import shiboken6

    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.show()
    runner = tab._runner
    failures: list[str] = []
    cancelled: list[bool] = []
    runner.failed.connect(failures.append)
    runner.cancelled.connect(lambda: cancelled.append(True))
    tab.set_recording(sample_recording())  # fuses once its terms are estimated
    qtbot.waitUntil(lambda: runner.running, timeout=RUN_TIMEOUT_MS)
    shiboken6.delete(tab._relay)
    qtbot.waitUntil(lambda: not runner.running, timeout=RUN_TIMEOUT_MS)
    assert failures == []
    assert cancelled  # it stopped at a partial after the relay went, not at its end
    assert "Traceback" not in capfd.readouterr().err
