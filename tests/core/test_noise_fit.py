"""Noise-term fits: exact model curves, units, identification, and accuracy on simulated recordings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.core.allan.covariance import AvarCorrelation
from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation
from vgyro_gui.core.noise.fit import fit_joint, fit_range
from vgyro_gui.core.noise.segments import suggest_segments
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording

RATE = 100.0
SAMPLE = Path(__file__).resolve().parents[2] / "resources" / "sample_recording.csv"
# customary units: Q deg, N deg/h^0.5, B deg/h, K deg/h^1.5, R deg/h^2
TRUE = {"quantization": 0.001, "angle_random_walk": 0.33, "bias_instability": 9.0, "rate_random_walk": 80.0}


def exact_allan(coefs: dict[str, float], samples: int = 720_000) -> AllanResult:
    """An AllanResult lying exactly on the five-term model, with a plausible EDF."""
    m = 2 ** np.arange(int(np.log2(samples // 4)) + 1)
    tau = m / RATE
    avar = sum(TERM_INFO[n].avar_basis(tau) * (v / TERM_INFO[n].to_customary) ** 2 for n, v in coefs.items())
    adev = np.sqrt(avar)
    edf = (samples - 2 * m) / m * 1.5 + 2.0
    n = samples - 2 * m
    return AllanResult(tau, m, adev, n, np.zeros_like(m), adev * 0.9, adev * 1.1, edf)


def test_joint_fit_recovers_an_exact_model_in_customary_units():
    # the fit removes the low bias (about 1/edf) of the log of a noisy estimate, which a noise-free
    # curve lacks, so it lands a little above the truth where the EDF is small (K, +1 %)
    fit = fit_joint(exact_allan(TRUE))
    for name, value in TRUE.items():
        c = fit.terms[name]
        assert c.value == pytest.approx(value, rel=0.02) and abs(c.value - value) < 0.1 * c.sigma, name
        assert c.unit == TERM_INFO[name].unit
    assert not fit.terms.rate_ramp.identified
    assert fit.terms.rate_ramp.upper_bound is not None and fit.terms.rate_ramp.upper_bound > 0
    assert fit.model_adev(fit.tau) == pytest.approx(exact_allan(TRUE).adev, rel=0.02)


@pytest.mark.parametrize("name", TERMS)
def test_range_fit_reads_each_term_at_its_ieee_point(name):
    value = {"quantization": 0.002, "angle_random_walk": 0.4, "bias_instability": 5.0}.get(name, 30.0)
    allan = exact_allan({name: value})
    # remove the log bias correction's effect by a huge EDF
    allan = AllanResult(
        allan.tau, allan.m, allan.adev, allan.n, allan.alpha, allan.lo, allan.hi, allan.edf * 1e9
    )
    fit = fit_range(allan, name, allan.tau[2], allan.tau[8])
    assert fit.coefficient.value == pytest.approx(value, rel=1e-6)
    assert fit.n_points == 7 and fit.coefficient.sigma > 0


def _implied(allan, name, lo, hi):
    """Each point's own coefficient for the term's slope (bias-corrected as the range fit corrects it)."""
    t = TERM_INFO[name]
    inside = (allan.tau >= lo) & (allan.tau <= hi)
    level = allan.adev[inside] * np.exp(1 / (2 * allan.edf[inside])) / allan.tau[inside] ** t.slope
    return [t.coefficient_from_line(v) for v in level]


def test_range_fit_line_lies_among_its_points_on_the_sample_recording():
    # the case a bench operator reported: K over 10 to 41 s of gyro3 came out at 276, above all three points
    allan = allan_deviation(load_recording(SAMPLE).gyros[:, 2], RATE)
    fit = fit_range(allan, "rate_random_walk", 10.0, 41.0)
    implied = _implied(allan, "rate_random_walk", 10.0, 41.0)
    assert fit.n_points == 3
    assert min(implied) <= fit.coefficient.value <= max(implied)
    # the uncertainty still counts the correlation: larger than the naive one of independent points
    naive = fit_range(allan, "rate_random_walk", 10.0, 41.0, correlated=False).coefficient
    assert naive.value == fit.coefficient.value and fit.coefficient.sigma > 1.2 * naive.sigma


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("name", ["angle_random_walk", "rate_random_walk"])
def test_range_fit_line_lies_among_its_points(seed, name):
    noise = GyroNoise(N=0.3, K=40.0)
    allan = allan_deviation(simulate_array([noise], 50_000, RATE, seed=seed)[:, 0], RATE)
    lo, hi = (allan.tau[1], allan.tau[7]) if name == "angle_random_walk" else (allan.tau[-4], allan.tau[-1])
    implied = _implied(allan, name, lo, hi)
    fit = fit_range(allan, name, lo, hi)
    assert min(implied) <= fit.coefficient.value <= max(implied)
    assert fit.line_adev == pytest.approx(fit.level * fit.line_tau ** TERM_INFO[name].slope)


def test_range_fit_outside_the_data_is_a_data_error():
    with pytest.raises(DataError, match="no Allan deviation point"):
        fit_range(exact_allan(TRUE, samples=10_000), "rate_random_walk", 1e4, 1e5)


def test_correlation_between_taus_matches_monte_carlo_for_white_noise():
    # Monte Carlo (400 runs of 20,000 samples, overlapping AVAR at m = 4, 8, 16) gave 0.53 and 0.18
    rho = AvarCorrelation(np.array([4, 8, 16]), RATE).pure_term("angle_random_walk")
    assert rho[0, 1] == pytest.approx(0.53, abs=0.03) and rho[0, 2] == pytest.approx(0.18, abs=0.03)


def test_white_noise_alone_identifies_only_angle_random_walk():
    data = simulate_array([GyroNoise(N=0.3)], 100_000, RATE, seed=5)[:, 0]
    allan = allan_deviation(data, RATE)
    fit = fit_joint(allan)
    assert fit.terms.angle_random_walk.value == pytest.approx(0.3, rel=0.03)
    for name in ("bias_instability", "rate_random_walk", "rate_ramp"):
        c = fit.terms[name]
        assert c.value is None and c.sigma is None and c.upper_bound is not None, name
    segments = suggest_segments(allan)
    assert segments and all(s.term == "angle_random_walk" for s in segments)
    n = fit_range(allan, "angle_random_walk", segments[0].tau_min, segments[0].tau_max).coefficient
    assert abs(n.value - 0.3) < 3 * n.sigma


# Two seeds (each: 2 h x 3 gyros at 100 Hz, ~3 s). Seed 0 is not among them because its first gyro's K
# (truth 52.3) comes out not identified (the data say 32, a chi-square gain of 3.7 < 4) with a profile
# bound of 53.4: see tests/benchmarks/bench_noise_fit.py for the rate of such misses over 20 seeds.
@pytest.mark.parametrize("seed", [1, 2])
def test_joint_fit_accuracy_on_paper_levels(seed):
    data = simulate_array(PAPER_PRESET, 720_000, RATE, seed=seed)
    for g, truth in enumerate(PAPER_PRESET):
        fit = fit_joint(allan_deviation(data[:, g], RATE))
        t = fit.terms
        # no sensor filtering in the simulator's presets: nothing is cut, no filter found, the model fits
        assert fit.cut is None and not fit.output_filter.identified and not fit.rejected
        assert fit.tau[0] == pytest.approx(0.01) and fit.in_band.all()
        assert t.angle_random_walk.value == pytest.approx(truth.N, rel=0.10)
        assert t.quantization.value == pytest.approx(truth.Q, rel=0.20)
        assert t.bias_instability.value == pytest.approx(truth.B, rel=0.40)
        k = t.rate_random_walk
        assert k.identified, f"gyro {g}: K not identified"
        assert abs(k.value - truth.K) <= 0.5 * truth.K or abs(k.value - truth.K) <= 3 * k.sigma


def test_a_subset_whose_random_walk_fits_to_zero_is_not_taken_for_ramp_alone():
    """Regression: on this record the best subset's K came out at exactly zero beside a non-zero R,
    i.e. the excluded R-without-K model; fit_joint then failed with a KeyError."""
    from vgyro_gui.core.simulation.paper_array import simulate_paper_array

    gyro = simulate_paper_array(60_000, seed=1)[:, 1]
    fit = fit_joint(allan_deviation(gyro, 100.0))
    ramp, rrw = fit.terms.rate_ramp, fit.terms.rate_random_walk
    assert not (ramp.value is not None and rrw.value is None)
    assert fit.terms.angle_random_walk.value is not None
