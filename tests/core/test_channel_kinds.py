"""Accelerometers (and temperatures) as channels: core.channel_kinds and analysis.analyze_channels."""

from __future__ import annotations

import allantools
import numpy as np
import pytest

from vgyro_gui.core.analysis import AnalysisSettings, analyze_channels, analyze_recording
from vgyro_gui.core.channel_kinds import (
    ACCELERATION_SCALE,
    ACCELEROMETER,
    GYRO,
    STANDARD_GRAVITY,
    channel_recording,
    channels_on_grid,
)
from vgyro_gui.core.noise.terms import TERMS, Coefficient
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.gaps import find_gaps
from vgyro_gui.io.loader import Recording

RATE = 100.0
SAMPLES = 20_000
# an accelerometer axis simulated as a gyro in "deg/s" would be, in m/s^2: N 0.12 m/s/h^0.5
ACCEL = GyroNoise(N=0.12, K=64.8)


def _imu(keep: np.ndarray | None = None, spike_at: int | None = None) -> Recording:
    """Two gyros, three accelerometer axes (gravity on z) and a temperature; ``keep`` the rows
    present (the others are gaps in t); a spike of 5 m/s^2 on acc_y at ``spike_at``."""
    gyros = simulate_array([GyroNoise(N=0.5)] * 2, SAMPLES, RATE, seed=3)
    acc = simulate_array([ACCEL] * 3, SAMPLES, RATE, seed=4) + [0.0, 0.0, STANDARD_GRAVITY]
    if spike_at is not None:
        acc[spike_at, 1] += 5.0
    temp = 25.0 + np.linspace(0.0, 2.0, SAMPLES)
    keep = np.ones(SAMPLES, dtype=bool) if keep is None else keep
    t = np.flatnonzero(keep) / RATE
    aux = {"acc_x": acc[keep, 0], "acc_y": acc[keep, 1], "acc_z": acc[keep, 2], "temp": temp[keep]}
    return Recording(
        path=None, t=t, gyros=gyros[keep], names=("g1", "g2"), rate_hz=RATE, gaps=find_gaps(t), aux=aux
    )


ACC = ("acc_x", "acc_y", "acc_z")


def test_accelerometer_names_units_and_the_bias_instability_in_mg():
    assert ACCELEROMETER.terms == (
        "quantization",
        "velocity_random_walk",
        "bias_instability",
        "acceleration_random_walk",
        "acceleration_ramp",
    )
    assert ACCELEROMETER.units == ("m/s", "m/s/h^0.5", "mg", "m/s/h^1.5", "m/s/h^2")
    # a flat Allan level of 1 mg / 0.664 is B = 1 mg: the fit gives it in m/s/h (deg/h read as m/s/h)
    b = ACCELEROMETER.coefficient(
        "bias_instability", Coefficient(3600 * STANDARD_GRAVITY * 1e-3, 36.0, None, "")
    )
    assert b.value == pytest.approx(1.0, rel=1e-12) and b.sigma == pytest.approx(36.0 / 3600 / 9.80665e-3)
    n = ACCELEROMETER.coefficient("angle_random_walk", Coefficient(None, None, 0.3, "deg/h^0.5"))
    assert (n.value, n.upper_bound, n.unit) == (None, 0.3, "m/s/h^0.5")
    assert ACCELERATION_SCALE["mg"] * STANDARD_GRAVITY == pytest.approx(1000.0, rel=1e-15)
    assert ACCELERATION_SCALE["ug"] == pytest.approx(1000 * ACCELERATION_SCALE["mg"], rel=1e-15)
    assert (
        GYRO.terms == TERMS
        and GYRO.coefficient("rate_ramp", Coefficient(2.0, 1.0, None, "x")).unit == "deg/h^2"
    )


def test_accelerometer_adev_is_allantools_oadev_in_m_s2_with_gravity_on_the_axis():
    rec = _imu()
    result = analyze_channels(rec, ACC)
    assert [g.name for g in result.gyros] == list(ACC)
    for g in result.gyros:
        data = rec.aux[g.name]
        taus, adev, _, _ = allantools.oadev(data, rate=RATE, data_type="freq", taus=g.allan.tau)
        np.testing.assert_allclose(taus, g.allan.tau, rtol=1e-12)
        np.testing.assert_allclose(g.allan.adev, adev, rtol=1e-9)
    z = result.gyros[2]
    # gravity does not enter: the same curve as the axis without its mean, and the note says so
    centred = analyze_channels(
        Recording(
            None, rec.t, rec.gyros, rec.names, RATE, aux={"acc_z": rec.aux["acc_z"] - STANDARD_GRAVITY}
        ),
        ("acc_z",),
    )
    np.testing.assert_allclose(z.allan.adev, centred.gyros[0].allan.adev, rtol=1e-6)
    assert any("acc_z 9.8" in note and "mean" in note and "gravity" in note for note in result.notes)
    # the velocity random walk as simulated, with the joint fit's goodness of fit
    vrw = ACCELEROMETER.coefficients(z.joint.terms)["velocity_random_walk"]
    assert vrw.value == pytest.approx(ACCEL.N, rel=0.05) and vrw.unit == "m/s/h^0.5"
    assert z.joint.dof > 0 and 0.0 <= z.joint.p_value <= 1.0


def test_accelerometers_take_the_gyros_gap_and_spike_policy():
    keep = np.ones(SAMPLES, dtype=bool)
    keep[5000:5400] = False
    rec = _imu(keep, spike_at=12_000)
    settings = AnalysisSettings()
    acc = analyze_channels(rec, ACC, settings)
    gyro = analyze_recording(rec, settings)
    assert acc.quality.gaps == gyro.quality.gaps == 1 and acc.quality.samples_used == SAMPLES - 400
    assert acc.quality.spike_t.tolist() == [120.0]  # the 5 m/s^2 spike, found as on a gyro
    spike = next(note for note in acc.notes if "spike" in note)
    assert "m/s^2" in spike and "deg/s" not in spike and "acc_y" in spike
    despiked = analyze_channels(rec, ACC, AnalysisSettings(despike=True))
    assert despiked.quality.despiked and despiked.gyros[1].allan.adev[0] < acc.gyros[1].allan.adev[0]


def test_temperature_on_the_analysis_grid_and_bad_channel_names():
    keep = np.ones(SAMPLES, dtype=bool)
    keep[100:150] = False
    rec = _imu(keep)
    t, temp = channels_on_grid(rec, ("temp",))
    assert temp.shape == (SAMPLES, 1) and np.isnan(temp[100:150]).all()
    assert temp[0, 0] == 25.0 and np.allclose(t, np.arange(SAMPLES) / RATE)
    t_long, temp_long = channels_on_grid(rec, ("temp",), "longest")
    assert len(t_long) == SAMPLES - 150 and not np.isnan(temp_long).any()
    with pytest.raises(DataError, match="no channel named acc_w"):
        channel_recording(rec, ("acc_x", "acc_w"))
    with pytest.raises(DataError, match="no accelerometer channel"):
        channel_recording(rec, ())
