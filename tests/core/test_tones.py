"""Tones: found in the spectrum, IEEE Std 952's sinusoidal term in the joint fit (issue 26)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.core.analysis import analyze_gyro
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.core.tones import Tone, find_tones

RATE = 100.0
NOISE = GyroNoise(N=0.3, B=3.0)
SAMPLES = 180_000  # 30 min


def _gyro(effects: SensorEffects | None = None, seed: int = 7) -> np.ndarray:
    return simulate_array([NOISE], SAMPLES, RATE, seed=seed, effects=effects)[:, 0]


def test_a_simulated_tone_is_recovered_and_n_is_as_without_it():
    tone = SensorEffects(tone_deg_s=0.05, tone_hz=19.6)
    with_tone = analyze_gyro(_gyro(tone), RATE, "gyro_z")
    without = analyze_gyro(_gyro(), RATE, "gyro_z")
    (found,) = with_tone.joint.tones
    assert found.frequency_hz == pytest.approx(19.6, rel=0.05)
    amplitude = with_tone.joint.sinusoids[0]
    assert amplitude.value == pytest.approx(0.05, rel=0.2) and amplitude.unit == "deg/s"
    assert found.amplitude == pytest.approx(0.05, rel=0.2)  # the spectrum's own reading
    n = with_tone.joint.terms.angle_random_walk.value
    assert n == pytest.approx(NOISE.N, rel=0.05)
    assert n == pytest.approx(without.joint.terms.angle_random_walk.value, rel=0.05)
    assert not with_tone.joint.rejected
    assert any("a tone at 19.6 Hz" in note and "part of the model" in note for note in with_tone.notes)
    assert not any("output filter" in note for note in with_tone.notes)


def test_no_tone_in_clean_noise():
    for seed in range(5):
        assert find_tones(_gyro(seed=seed), RATE) == ()
    assert analyze_gyro(_gyro(), RATE, "g").joint.tones == ()


def test_the_filter_roll_off_is_not_a_tone():
    """An output filter (a first-order low-pass at 5 Hz) bends the spectrum over tens of bins: no bin
    stands above its neighbourhood."""
    filtered = _gyro(SensorEffects(lowpass_hz=5.0))
    assert find_tones(filtered, RATE) == ()


def test_the_sampled_sinusoid_tends_to_ieee_for_slow_tones():
    tone = Tone(0.01, 1.0, 10.0, 0.0, (0.01,), (1.0,))
    tau = np.array([1.0, 10.0, 37.0])
    x = np.pi * 0.01 * tau
    ieee = (np.sin(x) ** 2 / x) ** 2
    assert tone.avar_basis(tau, 100.0) == pytest.approx(ieee, rel=1e-4)


def test_a_short_record_has_no_spectrum_test():
    assert find_tones(np.random.default_rng(0).standard_normal(500), RATE) == ()


#: SMAC-Group/imudata's data/adis_16405_imu1.rda (CC BY-NC-SA 4.0; University of Calgary, Dept. of
#: Geomatics Engineering), read with the ``rdata`` package and written as a CSV ``t,gyro_x,gyro_y,gyro_z``
#: (100 Hz, deg/s): not shipped (its licence is not the project's); point VGYRO_ADIS16405_CSV at it
ADIS = Path(os.environ.get("VGYRO_ADIS16405_CSV", "/tmp/adis/adis16405_imu1.csv"))


@pytest.mark.skipif(not ADIS.exists(), reason="ADIS16405 recording (SMAC-Group/imudata, converted) absent")
def test_the_adis16405_z_tone_is_found():
    """SMAC-Group/imudata's adis_16405_imu1 (CC BY-NC-SA 4.0), converted to CSV by hand: a tone near
    20 Hz on z only, and the joint fit accepts the model with it."""
    data = np.loadtxt(ADIS, delimiter=",", skiprows=1, max_rows=360_000)  # the first hour
    z = analyze_gyro(data[:, 3], RATE, "gyro_z")
    assert z.joint.tones and 17.0 < z.joint.tones[0].frequency_hz < 23.0
    assert z.joint.sinusoids[0].identified and not z.joint.rejected
    assert not any(17.0 < t.frequency_hz < 23.0 for t in find_tones(data[:, 1], RATE))
    assert not any(17.0 < t.frequency_hz < 23.0 for t in find_tones(data[:, 2], RATE))


def test_the_blocked_welch_equals_scipys():
    import scipy.signal

    from vgyro_gui.core.tones import welch

    x = np.random.default_rng(7).normal(size=100_003)
    for nperseg in (128, 2048):
        f, psd = welch(x, 100.0, nperseg)
        f2, psd2 = scipy.signal.welch(x, 100.0, "hann", nperseg, nperseg // 2, detrend=False)
        np.testing.assert_allclose(f, f2, rtol=1e-15)
        np.testing.assert_allclose(psd, psd2, rtol=1e-12)


def test_the_tone_search_reports_each_spectrum_and_hears_cancel():
    from vgyro_gui.core.progress import Cancelled

    x = _gyro()
    seen: list[float] = []
    assert find_tones(x, RATE, seen.append) == find_tones(x, RATE)
    assert len(seen) > 2 and seen[-1] == 1.0 and np.all(np.diff(seen) > 0)

    def cancel(fraction):
        raise Cancelled

    with pytest.raises(Cancelled):
        find_tones(x, RATE, cancel)
