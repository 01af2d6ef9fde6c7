"""Fuzzing session files opened through the window (File > Open session's code path) with hostile
JSON: every one ends in the restored session or an error dialog, never a traceback in a slot (which
pytest-qt turns into a failure) or a numpy warning, and the window never stays on "reading ...".
Each case is tallied in ``fuzzing.OUTCOMES`` (restored: ok; a dialog: a clean error; a wait past
20 s: a hang)."""

from __future__ import annotations

import json
import warnings

import numpy as np
from fuzzing import FUZZ, OUTCOMES, hostile_text
from hypothesis import given, settings
from hypothesis import strategies as st
from pytestqt.exceptions import TimeoutError

from vgyro_gui.io.session import save_session
from vgyro_gui.io.writer import write_recording

REGION = {"tau_min": 0.05, "tau_max": 2.0, "enabled": True}


def valid_session(folder) -> dict:
    """A session as the window saves it, of a small recording in ``folder``."""
    rng = np.random.default_rng(11)
    recording = write_recording(folder / "rec.csv", np.arange(300) / 100.0, rng.standard_normal((300, 2)))
    state = {
        "recording": {"path": str(recording), "units": "deg/s", "data_type": "rate"},
        "allan": {
            "taus": "octave",
            "detrend_order": None,
            "rate_hz": 100.0,
            "units": "deg/s",
            "sample_range": {"t_start_s": 0.0, "t_stop_s": 2.5},
            "mode": "range",
            "active_gyro": "gyro1",
            "regions": {"gyro1": {"angle_random_walk": REGION}},
            "despike": False,
            "deviation": "adev",
        },
        "fusion": {
            "terms": [{"name": "gyro1", "N_deg_rh": 0.3, "K_deg_h15": 0.0, "Q_deg": None, "sources": {}}],
            "correlation": [[1.0, 0.2], [0.2, 1.0]],
            "omega_std": 0.001,
            "arma_selection": "fixed",
            "arma_p": 2,
            "arma_q": 1,
            "arma_method": "ls",
            "samples": 280,
            "warmup_percent": 10,
            "detrend_order": 3,
            "quantization_in_r": True,
            "dynamic": False,
            "bandwidth_hz": None,
        },
        "results": {},
    }
    return json.loads((save_session(folder / "valid.vgyro", state)).read_text())


@settings(FUZZ, max_examples=15)
@given(data=st.data())
def test_hostile_sessions_end_in_the_session_or_an_error_dialog(qtbot, main_window, tmp_path, data):
    w = main_window
    path = tmp_path / "fuzz.vgyro"
    if not (tmp_path / "valid.vgyro").exists():
        valid_session(tmp_path)
    path.write_bytes(data.draw(hostile_text(json.loads((tmp_path / "valid.vgyro").read_text()))))
    restored = []
    w.sessions.restored.connect(restored.append)
    w.error_dialog = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            w.open_file(str(path))
            qtbot.waitUntil(lambda: bool(restored) or w.error_dialog is not None, timeout=20_000)
    except TimeoutError:
        OUTCOMES["hang"] += 1
        raise
    except BaseException:
        OUTCOMES["traceback"] += 1
        raise
    w.sessions.restored.disconnect(restored.append)
    if w.error_dialog is not None:
        text = w.error_dialog.text()
        clean = "\n" not in text and "internal error" not in text.lower() and "Traceback" not in text
        OUTCOMES["clean error" if clean else "traceback"] += 1
        assert clean, text
        w.error_dialog.accept()
    else:
        OUTCOMES["ok"] += 1
    assert "reading" not in w.statusBar().currentMessage()
