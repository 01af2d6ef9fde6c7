"""Issue 12: the noise model describes the data or says it does not; the sensor's bandwidth; real data."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation
from vgyro_gui.core.noise.fit import fit_joint
from vgyro_gui.core.noise.quality import P_REJECT, bandwidth_cut, longest_run, p_value
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects

RATE = 100.0
N_DEG_RT_S = 0.3 / 60.0


def exact(avar: np.ndarray, m: np.ndarray, samples: int) -> AllanResult:
    """An AllanResult lying exactly on ``avar`` with the EDF of white noise (about 1.5 (N - 2m) / m)."""
    adev = np.sqrt(avar)
    edf = (samples - 2 * m) / m * 1.5 + 2.0
    return AllanResult(m / RATE, m, adev, samples - 2 * m, np.zeros_like(m), adev * 0.9, adev * 1.1, edf)


def markov_avar(sigma: float, tc: float, tau: np.ndarray) -> np.ndarray:
    """IEEE Std 952's exponentially correlated noise: std ``sigma`` [deg/s], correlation time ``tc`` [s]."""
    x = tau / tc
    return sigma**2 * 2.0 / x * (1.0 - (3.0 - 4.0 * np.exp(-x) + np.exp(-2.0 * x)) / (2.0 * x))


def octave(samples: int) -> np.ndarray:
    return 2 ** np.arange(int(np.log2(samples // 4)) + 1)


def terms_below_band(fit, allan=None) -> list[str]:
    """Identified terms whose own curve rises above the measured curve's 99.9 % band over the tau
    range the fit claims to describe (white noise net of the output filter's tail, which the model
    takes from it)."""
    lo, hi = fit.claimed_tau
    inside = (fit.tau >= lo) & (fit.tau <= hi)
    tau = fit.tau[inside]
    upper = fit.curve_band()[1][inside]
    assert np.all(upper >= fit.model_adev(tau) * (1 - 1e-9)), "the model lies within the band it claims"
    own = fit.contributions(tau)
    own["angle_random_walk"] = np.sqrt(
        np.maximum(own["angle_random_walk"] ** 2 - fit.filter_reduction(tau), 0)
    )
    return [name for name, adev in own.items() if fit.terms[name].identified and np.any(adev > upper)]


def model_in_band(fit) -> bool:
    """Whether the model lies within the curve's 99.9 % band over the tau range it claims."""
    lo, hi = fit.claimed_tau
    claimed = (fit.tau >= lo) & (fit.tau <= hi)
    return bool(np.all(fit.in_band[claimed]))


def test_p_value_and_runs():
    assert p_value(10.0, 10) == pytest.approx(0.4405, abs=1e-3)
    assert math.isnan(p_value(3.0, 0))
    assert longest_run(np.array([True, False, True, True, False])) == (2, 3)
    assert longest_run(np.array([False, False])) is None


def test_exact_filtered_white_noise_is_cut_and_white_with_quantization_is_not():
    m = octave(720_000)
    tau = m / RATE
    filtered = exact(markov_avar(0.3, 0.02, tau), m, 720_000)  # white noise through a 20 ms one-pole
    cut = bandwidth_cut(filtered)
    assert cut is not None and 0.02 < cut.tau_s <= 0.32
    plain = exact(N_DEG_RT_S**2 / tau + 3 * 0.001**2 / tau**2, m, 720_000)
    assert bandwidth_cut(plain) is None


def test_a_model_the_data_reject_gets_the_note_scaled_sigmas_and_no_term_above_the_curve():
    # white noise plus a Markov bump at 20 s the five terms cannot describe (an exact curve: no luck involved)
    samples = 720_000
    m = octave(samples)
    tau = m / RATE
    clean = exact(N_DEG_RT_S**2 / tau, m, samples)
    bumped = exact(N_DEG_RT_S**2 / tau + markov_avar(0.004, 20.0, tau), m, samples)
    good, bad = fit_joint(clean), fit_joint(bumped)
    assert not good.rejected and good.quality_note("gyroX") is None
    assert bad.rejected and bad.p_value < P_REJECT
    note = bad.quality_note("gyroX")
    assert "gyroX" in note and "poor fit" in note
    assert bad.scale >= math.sqrt(bad.chi2 / bad.dof) * (1 - 1e-12) and bad.scale > 2
    assert bad.terms.angle_random_walk.sigma > 2 * good.terms.angle_random_walk.sigma
    assert terms_below_band(bad, bumped) == [] and model_in_band(bad)
    lo, hi = bad.claimed_tau
    assert f"from {lo:.3g} to {hi:.3g} s" in note


def test_band_limited_quantized_markov_gyros_give_the_white_level_bias_instability_and_random_walk():
    # 1 h at 100 Hz; a 10 Hz output filter, Markov noise (white well past its 0.05 s), ADC steps of 0.02 deg/s
    noises = [GyroNoise(N=g.N, B=g.B, K=g.K) for g in PAPER_PRESET]
    effects = SensorEffects(lowpass_hz=10.0, lsb=0.02, markov_sigma=0.01, markov_tau_s=0.05)
    data = simulate_array(noises, 360_000, RATE, seed=4, effects=effects)
    assert np.allclose(data / 0.02, np.round(data / 0.02))
    for g, noise in enumerate(noises):
        allan = allan_deviation(data[:, g], RATE)
        fit = fit_joint(allan)
        white = (noise.N / 60) ** 2 + 0.02**2 / (12 * RATE) + 2 * 0.01**2 * 0.05
        n = fit.terms.angle_random_walk
        assert fit.cut is not None and fit.tau[0] > 0.02, "the filtered taus are left out"
        assert n.value == pytest.approx(math.sqrt(white) * 60, rel=0.10)
        assert abs(n.value - math.sqrt(white) * 60) <= 3 * n.sigma
        b = fit.terms.bias_instability
        assert b.value == pytest.approx(noise.B, rel=0.40) or abs(b.value - noise.B) <= 3 * b.sigma
        assert not fit.terms.quantization.identified
        assert terms_below_band(fit, allan) == [] and fit.in_band.all()


@pytest.mark.skipif(not MIMU_DIR.is_dir(), reason="../shared/realdata/mimu4444 is not here")
def test_real_mpu9150_static_stretches_fit_or_say_poor_fit_and_no_term_misses_the_curve():
    counts = gyro_counts()
    segments = static_segments()[:4]
    cut = 0
    for first, last in segments:
        for imu in (0, 3):
            for axis in range(3):
                x = counts[first : last + 1, imu, axis] * GYRO_LSB_DEG_S
                allan = allan_deviation(x, RATE_HZ)
                fit = fit_joint(allan)
                note = fit.quality_note(f"imu{imu + 1}")
                if fit.rejected or not fit.in_band.all():
                    assert note is not None and "poor fit" in note and f"imu{imu + 1}" in note
                else:
                    assert note is None
                assert terms_below_band(fit, allan) == [] and model_in_band(fit), (first, imu, axis)
                cut += fit.cut is not None
    # the MPU-9150's digital low-pass filter shows at the shortest taus of most stretches
    assert cut >= len(segments) * 6 // 2


def test_a_tau_range_set_by_hand_is_used_as_given():
    data = simulate_array([GyroNoise(N=0.3, B=5.0)], 100_000, RATE, seed=2)[:, 0]
    allan = allan_deviation(data, RATE)
    fit = fit_joint(allan, tau_range=(0.1, 50.0))
    assert fit.tau[0] >= 0.1 and fit.tau[-1] <= 50.0 and fit.tau_range == (0.1, 50.0) and fit.cut is None
    assert fit.model_adev(fit.tau).shape == fit.tau.shape
    assert TERM_INFO["angle_random_walk"].unit == fit.terms.angle_random_walk.unit
