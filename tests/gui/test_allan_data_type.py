"""The Allan tab's "File holds" selector: a file re-read as rate, angle or delta-angle, in its units.

The file is a delta-angle recording of the sample's rates written WITHOUT a ``# data:`` line (the
writer always writes one, so it is written here by hand), so the loader reads it as rates by default
and only the selector can say what it holds.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from allan_helpers import ANALYSIS_TIMEOUT_MS, sample_recording, shown_tab

from vgyro_gui.core.analysis import AnalysisSettings, analyze_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.session import load_session, save_session

#: the first minute of the sample (6,000 samples x 3 gyros) keeps each load, analysis and fusion short
SAMPLES = 6000
RATE_HZ = 100.0


@pytest.fixture
def rates() -> np.ndarray:
    """The sample's rates [deg/s], (SAMPLES, 3)."""
    recording = sample_recording()
    assert recording.rate_hz == RATE_HZ
    return np.array(recording.gyros[:SAMPLES])


@pytest.fixture
def delta_file(tmp_path, rates):
    """``rates`` as per-sample angle increments [deg], with a t column and no units or data line."""
    path = tmp_path / "delta.csv"
    t = np.arange(len(rates)) / RATE_HZ
    table = np.column_stack([t, rates / RATE_HZ])
    np.savetxt(path, table, fmt="%.17g", delimiter=",", header="t,gyro1,gyro2,gyro3", comments="")
    assert "#" not in path.read_text()
    return path


def settled(window) -> bool:
    """The window's recording is read and the Allan analysis and fits are done."""
    allan = window.allan_tab
    return (
        window.recording is not None
        and allan.analysis is not None
        and not window._loader.running
        and not allan.runner.running
        and not allan.fit_panel.fitter.running
    )


def open_and_settle(qtbot, window, path) -> None:
    window.open_file(str(path))
    qtbot.waitUntil(lambda: settled(window), timeout=ANALYSIS_TIMEOUT_MS)


def shown_format(window) -> tuple[str, str, bool]:
    controls = window.allan_tab.controls
    return (*controls.file_format(), controls.data_type.isEnabled())


def test_switching_to_delta_angle_rereads_the_file_as_the_original_rates(
    qtbot, main_window, delta_file, rates
):
    w = main_window
    open_and_settle(qtbot, w, delta_file)
    assert shown_format(w) == ("deg/s", "rate", True)  # nothing declared: read as rate in deg/s
    assert w.recording.data_type == "rate"
    np.testing.assert_allclose(w.recording.gyros, rates / RATE_HZ, rtol=1e-15, atol=0)
    controls = w.allan_tab.controls
    assert [controls.file_units.itemText(i) for i in range(controls.file_units.count())] == [
        "deg/s",
        "rad/s",
        "deg/h",
    ]

    with qtbot.waitSignal(w.allan_tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        controls.data_type.setCurrentText("delta-angle")
    qtbot.waitUntil(lambda: settled(w), timeout=ANALYSIS_TIMEOUT_MS)

    assert (w.recording.data_type, w.recording.units) == ("delta-angle", "deg")
    assert shown_format(w) == ("deg", "delta-angle", True)
    assert [controls.file_units.itemText(i) for i in range(controls.file_units.count())] == ["deg", "rad"]
    assert w.fusion_tab.recording is w.recording  # both tabs got the reinterpreted recording
    error = np.max(np.abs(w.recording.gyros - rates))
    assert error < 1e-9, error
    # the tab's analysis is the core's on the original rates
    expected = analyze_array(rates, RATE_HZ, ("gyro1", "gyro2", "gyro3"), AnalysisSettings())
    shown = w.allan_tab.analysis
    assert shown.samples == SAMPLES and shown.rate_hz == RATE_HZ
    for got, want in zip(shown.gyros, expected.gyros):
        assert got.name == want.name
        np.testing.assert_allclose(got.allan.tau, want.allan.tau, rtol=1e-12)
        np.testing.assert_allclose(got.allan.adev, want.allan.adev, rtol=1e-9)
        np.testing.assert_allclose(got.allan.lo, want.allan.lo, rtol=1e-9)


def test_angle_units_follow_the_kind(qtbot, main_window, delta_file):
    w = main_window
    open_and_settle(qtbot, w, delta_file)
    controls = w.allan_tab.controls
    requests = []
    w.allan_tab.reinterpret_requested.connect(lambda u, d: requests.append((u, d)))
    controls.file_units.setCurrentText("rad/s")
    controls.data_type.setCurrentText("angle")  # rad/s -> rad
    controls.data_type.setCurrentText("rate")  # rad -> rad/s
    assert requests == [("rad/s", "rate"), ("rad", "angle"), ("rad/s", "rate")]
    qtbot.waitUntil(lambda: settled(w) and w.recording.units == "rad/s", timeout=ANALYSIS_TIMEOUT_MS)
    np.testing.assert_allclose(w.recording.gyros[:, 0], np.degrees(_column(delta_file, 1)), rtol=1e-14)


def _column(path, index: int) -> np.ndarray:
    return np.loadtxt(path, delimiter=",", skiprows=1)[:, index]


def test_a_bad_choice_gives_the_error_dialog_and_keeps_the_recording(qtbot, main_window, delta_file):
    w = main_window
    open_and_settle(qtbot, w, delta_file)
    before = w.recording
    # angle units for rate data (the selector never offers them; the signal's receiver must cope)
    w.allan_tab.reinterpret_requested.emit("deg", "rate")
    qtbot.waitUntil(lambda: w.error_dialog is not None and w.error_dialog.isVisible(), timeout=10000)
    text = w.error_dialog.text()
    assert "delta.csv" in text and "angle unit" in text and "Traceback" not in text
    assert w.recording is before and w.allan_tab.recording is before and w.fusion_tab.recording is before
    w.error_dialog.accept()

    # the file went away: the selector asks, the dialog says why, the selector shows the file as read
    w.error_dialog = None
    delta_file.unlink()
    w.allan_tab.controls.data_type.setCurrentText("delta-angle")
    qtbot.waitUntil(lambda: w.error_dialog is not None and w.error_dialog.isVisible(), timeout=10000)
    assert "delta.csv: no such file" in w.error_dialog.text()
    assert w.recording is before
    assert shown_format(w) == ("deg/s", "rate", True)
    w.error_dialog.accept()


def test_a_live_recording_disables_the_selector(qtbot, rates):
    live = replace(sample_recording(), path=None, units="deg/s", data_type="rate")
    with shown_tab(qtbot) as tab:
        with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
            tab.set_recording(live)
        assert not tab.controls.data_type.isEnabled() and not tab.controls.file_units.isEnabled()
        assert "live" in tab.controls.data_type.toolTip().lower()
        angle_file = replace(sample_recording(), units="rad/s", data_type="angle")
        tab.set_recording(angle_file)  # shown without a re-read request: the angle part of rad/s
        assert tab.controls.file_format() == ("rad", "angle") and tab.controls.data_type.isEnabled()


def test_a_session_reads_the_file_the_same_way(qtbot, main_window, new_window, delta_file, rates, tmp_path):
    w = main_window
    open_and_settle(qtbot, w, delta_file)
    with qtbot.waitSignal(w.allan_tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        w.allan_tab.controls.data_type.setCurrentText("delta-angle")
    qtbot.waitUntil(lambda: settled(w), timeout=ANALYSIS_TIMEOUT_MS)
    session = tmp_path / "delta.vgyro"
    assert w.sessions.save(session)
    saved = load_session(session)["recording"]
    assert (saved["units"], saved["data_type"]) == ("deg", "delta-angle")

    new_window.open_file(str(session))
    qtbot.waitUntil(lambda: settled(new_window), timeout=ANALYSIS_TIMEOUT_MS)
    assert new_window.recording.data_type == "delta-angle"
    assert shown_format(new_window) == ("deg", "delta-angle", True)
    assert np.max(np.abs(new_window.recording.gyros - rates)) < 1e-9


def test_session_recording_units_are_optional_and_checked(tmp_path, delta_file):
    state = {
        "recording": {"path": str(delta_file)},
        "allan": {
            "taus": "octave",
            "detrend_order": None,
            "rate_hz": RATE_HZ,
            "units": "deg/h",
            "sample_range": None,
            "mode": "range",
            "active_gyro": None,
            "regions": {},
            "despike": False,
            "deviation": "adev",
        },
        "fusion": {
            "terms": [],
            "correlation": None,
            "omega_std": None,
            "arma_selection": "fixed",
            "arma_p": 2,
            "arma_q": 1,
            "arma_method": "ls",
            "samples": None,
            "warmup_percent": 10,
            "detrend_order": 3,
            "quantization_in_r": True,
            "dynamic": True,
            "bandwidth_hz": None,
        },
        "results": {},
    }
    old = save_session(tmp_path / "old.vgyro", state)  # as sessions were before the selector
    assert "units" not in load_session(old)["recording"]
    state["recording"]["units"] = "furlong/fortnight"
    with pytest.raises(DataError, match=r"bad\.vgyro: cannot save the session: key 'recording\.units'"):
        save_session(tmp_path / "bad.vgyro", state)
