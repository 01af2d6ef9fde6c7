"""The Fusion tab's numbers as sure as they are (issues 27 and 33): a 2-sigma bound shown as a bound,
used or left out; a level the core did not read shown "—" with its reason; the ratio in words; the
static stretches only; one sensor recorded twice refused in a dialog; older sessions still open."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from board_helpers import published_terms
from fusion_helpers import RUN_TIMEOUT_MS, sample_recording

from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.gui.fusion.comparison_table import ARW_COLUMN, BI_COLUMN
from vgyro_gui.gui.fusion.digits import ratio_words, with_uncertainty
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.io.session import load_session, save_session
from vgyro_gui.workspace.fusion_state import LEFT_OUT, FusionSettings, FusionState


@pytest.fixture
def tab(qtbot):
    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 800)
    tab.show()
    yield tab
    tab.shutdown()


def _short(rec: Recording, samples: int = 1_500) -> Recording:
    return replace(rec, t=rec.t[:samples], gyros=rec.gyros[:samples], host_t=None, seq=None)


def _fuse(qtbot, tab, rec, terms):
    tab.workspace.set_noise_terms(terms)
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.set_recording(rec)
    return blocker.args[0]


def test_digits_follow_the_uncertainty_and_ratios_are_said_in_words():
    assert with_uncertainty(0.004567, 0.22) == "0.0046"  # sigma 0.0010: two digits of it
    assert with_uncertainty(0.15355, 0.0056) == "0.15355" and with_uncertainty(12345.0, 0.22) == "12300"
    assert with_uncertainty(3.14159, float("nan")) == "3.14" and with_uncertainty(None, 0.1) == "—"
    assert ratio_words(1.4311) == "1.43× lower" and ratio_words(0.5) == "2× higher"
    # the change of the second number: 1/1.012 is 1.2 % lower, 1/0.97 is 3.1 % higher
    assert ratio_words(1.012) == "1.2 % lower" and ratio_words(1.004) == "0.4 % lower"
    assert ratio_words(0.97) == "3.1 % higher" and ratio_words(1.0) == "equal"


def test_a_bound_shows_as_a_bound_and_may_be_left_out(qtbot, tab):
    rec = _short(sample_recording())
    r = _fuse(qtbot, tab, rec, published_terms(rec, k_bound=(0,)))
    cell = tab.params.terms_table.item(0, 1)  # K of gyro1: only its bound is known
    assert cell.text() == "≤ 150 (2σ bound)" and "2σ upper bound" in cell.toolTip()
    assert tab.params.terms_table.item(1, 1).text() == "100"  # a fitted K is a value
    assert r.terms[0].K_deg_h15 == 150.0 and r.terms[0].sources["K"] == "upper bound"
    cell.setText(cell.text())  # the bound as shown: nothing edited
    assert tab.state.terms[0].sources["K"] == "upper bound"
    # left out: K 0, said so in the cell; the default omega step (K_min sqrt(T)) would then be 0:
    # refused before running, until a bandwidth sets the step
    tab.params.bounds.setCurrentText("Leave the term out")
    assert tab.params.terms_table.item(0, 1).text() == "0 (K bound left out)"
    with qtbot.waitSignal(tab.error, timeout=1_000) as refused:
        tab.run()
    assert "default ω step K_min √T would be 0" in refused.args[0] and not tab.running
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.state.set(bandwidth_hz=5.0)
        tab.run()
    left = blocker.args[0]
    assert [t.K_deg_h15 for t in left.terms] == [0.0, 100.0, 100.0] and left.terms[0].sources["K"] == LEFT_OUT
    tab.params.bounds.setCurrentText("Use the 2σ bound")  # and back
    assert tab.state.terms[0].K_deg_h15 == 150.0 and tab.state.terms[0].sources["K"] == "upper bound"


def test_filters_that_do_not_settle_without_k_are_explained_not_a_traceback(qtbot, tab):
    rec = _short(sample_recording())
    _fuse(qtbot, tab, rec, published_terms(rec, k_bound=(0, 1)))
    # 0.03 Hz: at the omega steps that slow, the gain of a filter whose biases do not drift never settles
    tab.state.set(bounds="leave out", bandwidth_hz=0.03)
    with qtbot.waitSignal(tab.error, timeout=RUN_TIMEOUT_MS) as failed:
        tab.run()
    message = failed.args[0]
    assert "K is 0 for gyro1, gyro2 (left out)" in message and "internal error" not in message


def test_a_level_not_read_shows_a_dash_with_the_cores_reason(qtbot, tab):
    rec = _short(sample_recording(), 6_000)
    r = _fuse(qtbot, tab, rec, published_terms(rec))
    table = tab.results.comparison
    missing = 0
    for row, m in enumerate(r.metrics.values()):
        for column, level in ((ARW_COLUMN, m.arw_deg_rh), (BI_COLUMN, m.bi_deg_h)):
            item = table.item(row, column)
            if level is None:
                missing += 1
                assert item.text() == "—" and item.toolTip() == f"No level: {m.note}" and m.note
            else:
                assert item.text() != "—" and not item.toolTip().startswith("No level")
    assert missing  # 60 s of the paper's gyros: most curves have no white stretch or real minimum
    note = tab.results.ratio_note.text()
    words = ratio_words(r.ratio)
    said = "VG2's 1σ equals VG1's" if words == "equal" else f"VG2's 1σ is {words} than VG1's"
    assert said in note and "1× " not in note


def _with_motion(seed: int = 27) -> Recording:
    """Three gyros at rest for 60 s at 100 Hz but for a 50 deg/s turn from 20 to 24 s."""
    rate, samples = 100.0, 6_000
    data = simulate_array(PAPER_PRESET, samples, rate, seed=seed)
    data[2_000:2_400] += 50.0 * np.sin(np.linspace(0, np.pi, 400))[:, None]
    return Recording(None, np.arange(samples) / rate, data, ("gyro1", "gyro2", "gyro3"), rate)


def test_static_stretches_only_fuses_the_rest_and_is_kept_in_the_session(qtbot, tab):
    rec = _with_motion()
    everything = _fuse(qtbot, tab, rec, published_terms(rec))
    assert "⚠ The record moves (1 stretch," in tab.status.text()  # every sample: the turn fused as drift
    static = fusion_input(rec, segment="static")
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS) as blocker:
        tab.params.segment.setCurrentText("Static stretches only")
    r = blocker.args[0]
    assert (
        tab.state.settings.segment == "static" and tab._input.note == static.note and "static" in static.note
    )
    present = np.isfinite(tab._input.data).all(axis=1).sum()
    assert present == np.isfinite(static.data).all(axis=1).sum() < rec.samples
    assert r.mean_std < 0.5 * everything.mean_std  # the turn is no longer "noise"
    assert "The record moves" not in tab.status.text()
    assert tab.session_state()["segment"] == "static"
    # a session written before the key opens with every sample; a bad value is refused by name
    old = {k: v for k, v in tab.session_state().items() if k not in ("segment", "bounds")}
    assert FusionSettings.from_session(old).segment == "all"
    state = FusionState()
    state.restore({**old, "terms": [], "correlation": None})
    assert state.settings.segment == "all" and state.settings.bounds == "use"


def test_a_session_with_a_bad_segment_is_refused_by_key(tmp_path):
    from tests.io.test_session_file import make_recording, make_state

    state = make_state(make_recording(tmp_path / "rec.csv"))
    path = save_session(tmp_path / "s.vgyro", state)  # no segment: an older session, opens
    assert "segment" not in load_session(path)["fusion"]
    document = json.loads(path.read_text())
    document["fusion"]["segment"] = "moving"
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match="fusion.segment"):
        load_session(path)


def test_one_sensor_recorded_twice_is_refused_in_a_dialog(qtbot, main_window):
    rec = _short(sample_recording(), 3_000)
    twice = replace(rec, gyros=np.column_stack([rec.gyros, rec.gyros[:, 1]]), names=(*rec.names, "copy"))
    tab = main_window.fusion_tab
    tab.workspace.set_noise_terms(published_terms(twice))
    said = []  # the status when the error is said (the Allan tab may publish new terms right after)
    tab.error.connect(lambda _message: said.append(tab.status.text()))
    with qtbot.waitSignal(tab.error, timeout=RUN_TIMEOUT_MS) as blocker:
        main_window.workspace.set_recording(twice)
    message = blocker.args[0]
    assert "gyro2" in message and "copy" in message and "same sensor" in message
    assert "\n" not in message and "internal error" not in message and "Traceback" not in message
    dialog = main_window.error_dialog
    assert dialog.isVisible() and dialog.text() == message
    assert said[0] == f"Fusion failed: {message}" and tab.last_run is None


def test_a_failed_run_says_so_instead_of_running(qtbot, tab):
    rec = _short(sample_recording(), 6_000)
    data = rec.gyros
    copies = replace(rec, gyros=np.column_stack([data[:, 0], data[:, 0], data[:, 1]]))
    tab.workspace.set_noise_terms(published_terms(copies))
    with qtbot.waitSignal(tab.error, timeout=RUN_TIMEOUT_MS) as failed:
        tab.set_recording(copies)
    assert "look like the same sensor recorded twice" in failed.args[0]
    assert tab.results.ratio_note.text().startswith("The run failed")
