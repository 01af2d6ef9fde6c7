"""The per-tab states: fusion settings declared once, terms held as numbers, one recording at a time,
the live source's rate and the host-clock check."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from vgyro_gui.core.fusion.options import FusionOptions
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.errors import DataError
from vgyro_gui.workspace.fusion_state import SETTINGS, FusionSettings, FusionState, parse_term
from vgyro_gui.workspace.live_state import LiveSource, LiveState, frame_rates
from vgyro_gui.workspace.model import Workspace

TERMS = (GyroTermsUsed("g1", 0.3, 10.0, 0.001, {"N": "fit"}), GyroTermsUsed("g2", 0.4, 12.0, None, {}))


def test_the_settings_default_to_the_cores_options_and_map_onto_them():
    assert FusionSettings().options() == FusionOptions()
    o = FusionSettings(arma_p=1, arma_q=0, warmup_percent=25, omega_std=0.002).options()
    assert o.arma_order == (1, 0) and o.warmup_fraction == 0.25 and o.omega_std == 0.002
    assert FusionSettings(omega_std=0.002, bandwidth_hz=3.0).options().omega_std is None  # tuned
    assert SETTINGS == tuple(f.name for f in fields(FusionSettings))


def test_an_older_session_without_a_setting_keeps_its_default():
    full = FusionSettings(bandwidth_hz=4.0, samples=9000).to_session()
    assert FusionSettings.from_session(full) == FusionSettings(bandwidth_hz=4.0, samples=9000)
    del full["bandwidth_hz"]  # version 1 sessions before the bandwidth
    assert FusionSettings.from_session(full).bandwidth_hz is None


def test_settings_changes_are_evented_once():
    state, seen = FusionState(), []
    state.settings_changed.connect(seen.append)
    state.set(warmup_percent=30)
    state.set(warmup_percent=30)
    assert [s.warmup_percent for s in seen] == [30]
    with pytest.raises(TypeError):
        state.set(no_such_setting=1)


def test_terms_are_numbers_edits_are_marked_and_reset():
    state = FusionState()
    state.set_terms(TERMS, "From the joint fit")
    state.edit_term(0, "K_deg_h15", 20.0)
    assert state.terms[0].K_deg_h15 == 20.0 and state.terms[0].sources["K"] == "edited"
    assert state.given[0].K_deg_h15 == 10.0
    doc = state.to_session()
    assert doc["terms"][0] == {"name": "g1", "N_deg_rh": 0.3, "K_deg_h15": 20.0, "Q_deg": 0.001,
                               "sources": {"N": "fit", "K": "edited"}}  # fmt: skip
    state.reset_terms()
    assert state.terms == TERMS


def test_a_sessions_edits_go_over_the_terms_that_arrive():
    saved = FusionState()
    saved.set_terms(TERMS, "x")
    saved.edit_term(1, "N_deg_rh", 0.9)
    saved.set_correlation(np.array([[1.0, 0.2], [0.2, 1.0]]))
    state = FusionState()
    state.restore(saved.to_session())
    assert state.take_pending_correlation(3) is None  # another shape: not used
    state.restore(saved.to_session())
    state.set_terms(TERMS, "fresh")
    assert state.terms[1].N_deg_rh == 0.9 and state.terms[0] == TERMS[0]
    assert state.take_pending_correlation(2)[0, 1] == 0.2


@pytest.mark.parametrize(("text", "key", "value"), [("0.5", "N", 0.5), ("1,5", "K", 1.5), ("", "Q", None)])
def test_a_typed_term_reads(text, key, value):
    assert parse_term(text, "g1", key) == value


@pytest.mark.parametrize(("text", "key"), [("abc", "N"), ("0", "N"), ("-1", "K"), ("inf", "Q"), ("", "N")])
def test_a_typed_term_that_does_not_read_names_gyro_and_term(text, key):
    with pytest.raises(DataError, match=f"g1 {key}: .* must be a number"):
        parse_term(text, "g1", key)


def test_opening_a_recording_forgets_the_previous_ones_state():
    ws, events = Workspace(), []
    ws.fusion.set_terms(TERMS, "x")
    ws.fusion.set_correlation(np.eye(2))
    ws.set_fusion_result(object())
    ws.fusion_changed.connect(events.append)
    generation = ws.generation
    ws.set_recording(None)
    assert ws.fusion.terms == () and ws.fusion.correlation is None and ws.fusion_result is None
    assert events == [None] and not ws.is_current(generation) and ws.is_current(ws.generation)


def test_frames_reach_the_live_state_listeners_with_the_sources_rate():
    live, seen = LiveState(), []
    live.frames.connect(lambda t, rates, hz: seen.append((len(t), hz)))
    live.push_frames(np.arange(3.0), np.zeros((3, 2)))  # no source: nothing
    live.set_source(LiveSource("/dev/x", "ascii", 62.5))
    live.push_frames(np.arange(3.0), np.zeros((3, 2)))
    assert seen == [(3, 62.5)]


def test_the_host_clock_check_warns_when_t_runs_at_another_rate():
    live = LiveState()
    live.set_source(LiveSource("/dev/y", "ascii", 62.5))
    n = 301
    host_t = 1000.0 + np.arange(n) / 100.0  # the device sends 100 frames a second
    assert frame_rates(np.arange(50) / 62.5, host_t[:50]) is None  # under 1 s of host time
    warning = live.check_clock(np.arange(n) / 62.5, host_t)  # t = seq / 62.5
    assert warning is not None and "100 Hz by the host clock, not the 62.5 Hz" in warning
    assert live.check_clock(np.arange(n) / 100.0, host_t) is None  # a rate that agrees clears it
    live.check_clock(np.arange(n) / 62.5, host_t)
    live.set_source(LiveSource("/dev/z", "ascii", 100.0))  # a new source: its own check
    assert live.clock_warning is None


def test_the_allan_kind_needs_accelerometers_and_brings_its_units():
    from vgyro_gui.core.channel_kinds import ACCELERATION_SCALE
    from vgyro_gui.core.recording import Recording
    from vgyro_gui.workspace.allan_state import KIND_UNITS

    assert set(KIND_UNITS["accelerometer"]) == set(ACCELERATION_SCALE)
    t = np.arange(200) / 100.0
    gyros_only = Recording(None, t, np.zeros((200, 1)), ("gyro1",), 100.0)
    imu = Recording(None, t, np.zeros((200, 1)), ("gyro1",), 100.0, aux={"acc_x": np.zeros(200), "temp": t})
    ws = Workspace()
    ws.set_recording(imu)
    assert ws.allan.accelerometers == ("acc_x",)
    ws.allan.set_kind("accelerometer")
    assert (ws.allan.settings.kind, ws.allan.settings.units) == ("accelerometer", "mg")
    ws.allan.set(units="ug")
    ws.set_recording(imu)  # another recording with accelerometers: the choice stays
    assert (ws.allan.settings.kind, ws.allan.settings.units) == ("accelerometer", "ug")
    ws.set_recording(gyros_only)  # none: back to the gyros, in a rate unit
    assert (ws.allan.settings.kind, ws.allan.settings.units) == ("gyro", "deg/h")
    with pytest.raises(ValueError, match="unknown sensor kind"):
        ws.allan.set_kind("magnetometer")


def test_temperature_compensation_is_one_setting_of_both_tabs():
    ws = Workspace()
    seen = []
    ws.allan.settings_changed.connect(lambda s: seen.append(("allan", s.temp_compensate)))
    ws.fusion.settings_changed.connect(lambda s: seen.append(("fusion", s.temp_compensate)))
    ws.fusion.set(temp_compensate=True)  # the fusion's terms must come from a compensated analysis
    assert ws.allan.settings.temp_compensate and ws.allan.settings.request().temp_compensate
    ws.allan.set(temp_compensate=False)
    assert not ws.fusion.settings.temp_compensate
    # each state told once of each change
    assert sorted(seen) == [("allan", False), ("allan", True), ("fusion", False), ("fusion", True)]
