"""Thermal sensitivity and compensation (issue 26)."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.analysis import analyze_gyro
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.core.thermal import compensate, fit_thermal

RATE = 10.0
SAMPLES = int(8 * 3600 * RATE)  # 8 h, four temperature cycles of 2 h
SENSITIVITY = 40.0  # deg/h/degC


def _record(lag_s: float, sensitivity: float = SENSITIVITY):
    effects = SensorEffects(
        thermal_deg_h_per_degc=sensitivity, thermal_lag_s=lag_s, temp_swing_degc=5.0, temp_cycle_s=7200.0
    )
    rate = simulate_array([GyroNoise(N=0.5, B=2.0)], SAMPLES, RATE, seed=11, effects=effects)[:, 0]
    return rate, effects.temperature_degc(np.arange(SAMPLES) / RATE)


def test_a_linear_thermal_drift_is_recovered_within_10_percent():
    rate, temp = _record(0.0)
    fit = fit_thermal(rate, temp, RATE)
    assert fit.sensitivity.value == pytest.approx(SENSITIVITY, rel=0.1)
    assert fit.sensitivity.unit == "deg/h/degC" and fit.sensitivity.sigma > 0
    assert fit.follows and abs(fit.correlation) > 0.9
    assert "temperature" in fit.note("gyro1")


def test_a_lagged_thermal_drift_is_recovered_by_the_lagged_model():
    lag_s = 900.0
    rate, temp = _record(lag_s)
    fit = fit_thermal(rate, temp, RATE)
    assert fit.lagged_sensitivity.value == pytest.approx(SENSITIVITY, rel=0.1)
    assert fit.lag_s == pytest.approx(lag_s, rel=0.3)
    # the plain slope sees only the in-phase part, cos(atan(w L)) of it
    w = 2 * np.pi / 7200.0
    assert fit.sensitivity.value == pytest.approx(SENSITIVITY / (1 + (w * lag_s) ** 2), rel=0.1)


def test_no_thermal_drift_is_not_said_to_follow_temperature():
    rate, temp = _record(0.0, sensitivity=0.0)
    fit = fit_thermal(rate, temp, RATE)
    assert not fit.follows
    assert abs(fit.sensitivity.value) < 3 * fit.sensitivity.sigma


def test_compensation_takes_the_thermal_drift_out_of_k_and_r():
    rate, temp = _record(600.0)
    raw = analyze_gyro(rate, RATE, "g").joint.terms
    fit = fit_thermal(rate, temp, RATE)
    done = analyze_gyro(compensate(rate, temp, fit, RATE), RATE, "g").joint.terms
    clean = simulate_array([GyroNoise(N=0.5, B=2.0)], SAMPLES, RATE, seed=11)[:, 0]
    truth = analyze_gyro(clean, RATE, "g").joint.terms
    assert raw.rate_random_walk.identified or raw.rate_ramp.identified  # the drift read as K or R
    for name in ("rate_random_walk", "rate_ramp"):
        assert done[name].identified == truth[name].identified, name
    assert done.angle_random_walk.value == pytest.approx(truth.angle_random_walk.value, rel=0.02)


def test_a_constant_temperature_gives_no_fit():
    assert fit_thermal(np.zeros(1000), np.full(1000, 25.0), RATE) is None
