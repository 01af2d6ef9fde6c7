"""Short records: a term is identified only where the record holds its slope (issue 26, item 3)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.core.analysis import analyze_gyro
from vgyro_gui.core.noise.resolved import B_EVIDENCE_CHI2
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects

RATE = 100.0
#: SMAC-Group/imudata's data/adis_16405_imu1.rda (CC BY-NC-SA 4.0; University of Calgary, Dept. of
#: Geomatics Engineering), read with the ``rdata`` package and written as a CSV ``t,gyro_x,gyro_y,gyro_z``
#: (100 Hz, deg/s): not shipped (its licence is not the project's); point VGYRO_ADIS16405_CSV at it
ADIS = Path(os.environ.get("VGYRO_ADIS16405_CSV", "/tmp/adis/adis16405_imu1.csv"))


def test_b_on_a_short_filtered_record_is_not_identified():
    """10 s of white noise through a sensor's filter and ADC: no floor within reach."""
    effects = SensorEffects(lowpass_hz=20.0, lsb=0.05)
    for seed in range(3):
        x = simulate_array([GyroNoise(N=2.4, B=30.0)], 1000, RATE, seed=seed, effects=effects)[:, 0]
        result = analyze_gyro(x, RATE, "g")
        b = result.joint.terms.bias_instability
        assert not b.identified, seed
        if "bias_instability" in result.joint.unresolved:
            assert b.upper_bound is not None and any("B not identified" in n for n in result.notes)


def test_b_on_a_long_record_that_reaches_its_floor_stays_identified():
    x = simulate_array([GyroNoise(N=0.3, B=20.0)], 360_000, RATE, seed=4)[:, 0]
    joint = analyze_gyro(x, RATE, "g").joint
    assert joint.unresolved == ()
    assert joint.terms.bias_instability.value == pytest.approx(20.0, rel=0.2)


@pytest.mark.skipif(not ADIS.exists(), reason="ADIS16405 recording (SMAC-Group/imudata, converted) absent")
def test_b_on_5_to_30_s_of_an_adis16405_is_not_identified():
    """imu1's three axes, 5, 10 and 30 s from its start and from 10 min: no floor (its B is 28 deg/h,
    reached past 100 s); the model with B never beats white noise in its place by 9.55."""
    data = np.loadtxt(ADIS, delimiter=",", skiprows=1, max_rows=70_000)
    for start in (0, 60_000):
        for length in (500, 1000, 3000):
            for column in (1, 2, 3):
                joint = analyze_gyro(data[start : start + length, column], RATE, "g").joint
                b = joint.terms.bias_instability
                assert not b.identified, (start, length, column, joint.b_evidence)


def test_b_of_3_deg_h_on_a_1_h_record_passes_the_likelihood_ratio_test():
    """1 h at 100 Hz, N = 0.356 deg/sqrt(h), B = 3 deg/h (the floor meets N at 115 s): the chosen model
    with B beats white noise in its place by more than 9.55 (p 0.001) in these seeds (8 of 10 over
    seeds 0-9; one is chosen and falls short at 8.2, one is not chosen by the selection)."""
    for seed in (1, 2):  # seed 0: the flag's test
        x = simulate_array([GyroNoise(N=0.356, B=3.0)], 360_000, RATE, seed=seed)[:, 0]
        joint = analyze_gyro(x, RATE, "g").joint
        assert joint.b_evidence > B_EVIDENCE_CHI2 and joint.unresolved == (), seed
        assert joint.terms.bias_instability.value == pytest.approx(3.0, rel=0.3), seed


def test_no_b_on_white_noise_with_rate_random_walk():
    """White noise and K over 1 h: B is never chosen, and the best model with B gains nothing worth
    the selection's threshold over the best without it (no false floor from a rise)."""
    for seed in range(2):
        x = simulate_array([GyroNoise(N=0.356, K=0.5)], 360_000, RATE, seed=100 + seed)[:, 0]
        joint = analyze_gyro(x, RATE, "g").joint
        assert not joint.terms.bias_instability.identified and joint.b_rival_gain < 4.0, seed


def test_a_floor_a_rise_could_explain_is_flagged():
    """Seed 0 of the 1 h B = 3 deg/h record: B passes the test, but N + K describe the curve within
    chi2 = 2.9 of N + B: B stays identified and a note says the record does not tell a floor from a
    rise."""
    x = simulate_array([GyroNoise(N=0.356, B=3.0)], 360_000, RATE, seed=0)[:, 0]
    result = analyze_gyro(x, RATE, "g")
    assert result.joint.terms.bias_instability.identified and result.joint.b_rival_gain < 4.0
    assert any("does not tell a floor from a slow rise" in n for n in result.notes)


def test_a_rise_a_floor_would_describe_as_well_is_said():
    """The bundled 3-minute sample (paper levels: B 7.8 and 8.5, K 120 and 61 deg/h^1.5 on gyros 2, 3):
    its joint fits take K from the last three taus; a floor in its place does about as well."""
    from vgyro_gui.assets import resource_path
    from vgyro_gui.io.loader import load_recording

    recording = load_recording(resource_path("sample_recording.csv"))
    for column in (1, 2):
        result = analyze_gyro(recording.gyros[:, column], recording.rate_hz, "g")
        assert result.joint.terms.rate_random_walk.identified
        assert any("does not tell a slow rise from a floor" in n for n in result.notes), column


def test_a_long_clean_rise_is_not_said_to_be_a_floor():
    x = simulate_array([GyroNoise(N=0.3, K=60.0)], 360_000, RATE, seed=5)[:, 0]
    result = analyze_gyro(x, RATE, "g")
    assert result.joint.terms.rate_random_walk.identified
    assert not any("slow rise from a floor" in n for n in result.notes)
