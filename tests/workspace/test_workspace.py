"""The Qt-free workspace: events, the typed noise terms, the analysis cache and the session document."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording
from vgyro_gui.workspace.allan_state import AllanSettings
from vgyro_gui.workspace.events import Event
from vgyro_gui.workspace.fusion_state import FusionSettings
from vgyro_gui.workspace.model import Workspace
from vgyro_gui.workspace.selection import AnalysisRequest
from vgyro_gui.workspace.session import session_document
from vgyro_gui.workspace.terms import RecordingRef, term_set_from


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("ws") / "rec.csv"
    data = simulate_array(PAPER_PRESET, 3000, 100.0, seed=4)
    write_recording(path, np.arange(3000) / 100.0, data, rate_hz=100.0)
    return load_recording(path)


@pytest.fixture(scope="module")
def analysis(recording):
    return analyze_recording(recording)


def test_events_call_each_callback_once_in_order():
    event, seen = Event("x"), []
    first, second = (lambda v: seen.append(("a", v))), (lambda v: seen.append(("b", v)))
    event.connect(first)
    event.connect(second)
    event.connect(first)
    event.emit(1)
    event.disconnect(first)
    event.emit(2)
    assert seen == [("a", 1), ("b", 1), ("b", 2)]


def test_terms_belong_to_their_recording_and_names_must_match(recording, analysis):
    terms = term_set_from(analysis, "joint", recording=recording)
    assert terms.belongs_to(recording) and terms.source == "joint fit"
    shorter = replace(recording, t=recording.t[:2000], gyros=recording.gyros[:2000])
    assert not terms.belongs_to(shorter)
    assert terms.for_names(("gyro3", "gyro1", "gyro2"))[0] == analysis.gyros[2].joint.terms
    with pytest.raises(DataError, match="noise terms for gyros gyro1, gyro2, gyro3, but the recording has"):
        terms.for_names(("x", "gyro1", "gyro2"))
    assert RecordingRef.of(recording).label() == "rec.csv (3,000 samples)"


def test_slope_fit_terms_borrow_the_joint_fit_where_no_range_gives_one(recording, analysis):
    shown = {g.name: g.joint.terms for g in analysis.gyros}
    gyro1 = analysis.gyros[0]
    empty = replace(gyro1.joint.terms.angle_random_walk, value=None, sigma=None, upper_bound=None)
    shown["gyro1"] = replace(gyro1.joint.terms, angle_random_walk=empty)
    terms = term_set_from(analysis, "range", shown, recording, "whole recording")
    assert terms.terms[0].angle_random_walk == gyro1.joint.terms.angle_random_walk
    assert terms.detail == "whole recording; N of gyro1 from the joint fit (no slope fit)"
    every = term_set_from(
        analysis,
        "range",
        {g.name: replace(g.joint.terms, angle_random_walk=empty) for g in analysis.gyros},
        recording,
    )
    assert every.detail == "N of every gyro from the joint fit (no slope fit)"
    assert terms.describe().startswith("From the Allan tab's slope fits (whole recording; N of gyro1")


def test_an_analysis_is_stored_for_its_recording_and_request_and_publishes_terms(recording, analysis):
    ws, seen = Workspace(), []
    ws.noise_terms_changed.connect(seen.append)
    ws.set_recording(recording)
    request = AnalysisRequest()
    assert ws.analysis_for(recording, request) is None
    ws.set_analysis(recording, request, analysis)
    assert ws.analysis_for(recording, request) is analysis and ws.analyses == 1
    assert ws.analysis_for(recording, replace(request, detrend_order=1)) is None
    assert len(seen) == 1 and ws.terms_for_fusion() is seen[0]
    ws.set_recording(replace(recording, t=recording.t[:2000], gyros=recording.gyros[:2000]))
    assert ws.analysis is None and ws.noise_terms is None and ws.terms_for_fusion() is None


def test_a_session_is_written_from_the_workspace(recording, analysis):
    ws = Workspace()
    with pytest.raises(DataError, match="open a recording file first"):
        session_document(ws)
    ws.set_recording(recording)
    with pytest.raises(DataError, match="wait until the recording is analysed"):
        session_document(ws)
    ws.set_analysis(recording, AnalysisRequest(), analysis)
    ws.allan.requested = True
    ws.allan.set(despike=True)
    ws.fusion.set(warmup_percent=20)
    doc = session_document(ws)
    assert doc["recording"] == {"path": str(recording.path), "units": "deg/s", "data_type": "rate"}
    assert doc["allan"] == {
        **AllanSettings(rate_hz=recording.rate_hz, despike=True).to_session(),
        "mode": "range",
        "active_gyro": None,
        "regions": {},
    }
    settings = FusionSettings(warmup_percent=20).to_session()
    assert doc["fusion"] == {"terms": [], "correlation": None, **settings}
    coefficients = doc["results"]["allan"]["coefficients"]
    assert set(coefficients) == {"gyro1", "gyro2", "gyro3"}
    assert doc["results"]["allan"]["terms_source"] == "range fits" and doc["results"]["fusion"] is None
