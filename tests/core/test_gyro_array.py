"""The simulator: each IEEE Std 952 term alone is given back by the Allan deviation, the stream is
block-size invariant, and correlation, common mode and validation behave."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator, GyroNoise, simulate_array
from vgyro_gui.core.simulation.noise_sources import (
    FLICKER_ADEV_FACTOR,
    FLICKER_FLAT_M,
    ar1_allan_variance,
    flicker_bank,
)
from vgyro_gui.errors import DataError

H = 3600.0  # s per hour


def adev_at(gyros: np.ndarray, rate_hz: float, tau_s: float) -> tuple[float, np.ndarray]:
    """The grid tau nearest ``tau_s`` and each gyro's Allan deviation there (deg/s)."""
    results = [allan_deviation(g, rate_hz, taus=[tau_s], confidence=False) for g in gyros.T]
    return float(results[0].tau[0]), np.array([r.adev[0] for r in results])


# --- calibration: each term alone ----------------------------------------------------------------


def test_quantization_read_at_tau_sqrt3_gives_q():
    rate, q = 100.0, 0.002
    y = simulate_array([GyroNoise(Q=q)] * 3, 200_000, rate, seed=11)
    tau, adev = adev_at(y, rate, math.sqrt(3))
    q_hat = adev * tau / math.sqrt(3)  # sigma = sqrt3 Q / tau, read at tau = sqrt3 (grid: 1.73 s)
    np.testing.assert_allclose(q_hat, q, rtol=0.02)


def test_white_rate_read_at_1s_gives_n():
    rate, n = 100.0, 0.3
    y = simulate_array([GyroNoise(N=n)] * 3, 600_000, rate, seed=12)
    tau, adev = adev_at(y, rate, 1.0)
    assert tau == 1.0
    n_hat = adev * 60.0  # deg/s^0.5 -> deg/h^0.5
    np.testing.assert_allclose(n_hat, n, rtol=0.03)
    assert abs(n_hat.mean() / n - 1) < 0.015


@pytest.mark.parametrize(("tau", "rtol"), [(0.02, 0.02), (0.1, 0.02), (1.0, 0.03), (10.0, 0.05)])
def test_flicker_flat_level_over_0664_gives_b(flicker_gyros, tau, rtol):
    """Read at 2 to 1000 samples; the tolerance follows the estimate's spread (edf ~ 5e5 to 1e3)."""
    _, adev = adev_at(flicker_gyros, 100.0, tau)
    b_hat = adev * H / FLICKER_ADEV_FACTOR  # flat level / 0.664, deg/s -> deg/h
    assert abs(b_hat.mean() / 10.0 - 1) < rtol, b_hat


@pytest.fixture(scope="module")
def flicker_gyros() -> np.ndarray:
    """Three gyros with B = 10 deg/h only, 10^6 samples (2.8 h) at 100 Hz."""
    return simulate_array([GyroNoise(B=10.0)] * 3, 1_000_000, 100.0, seed=13)


def test_rate_random_walk_read_at_3s_gives_k():
    rate, k = 10.0, 50.0
    y = simulate_array([GyroNoise(K=k)] * 3, 300_000, rate, seed=14)
    tau, adev = adev_at(y, rate, 3.0)
    k_hat = adev * H**1.5  # deg/s^1.5 -> deg/h^1.5 (tau = 3 s exactly)
    assert tau == 3.0
    np.testing.assert_allclose(k_hat, k, rtol=0.03)


def test_rate_ramp_read_at_tau_sqrt2_gives_r():
    rate, r = 10.0, 1000.0
    y = simulate_array([GyroNoise(R=r)], 20_000, rate, seed=15)
    np.testing.assert_allclose(y[:, 0], r / H**2 * np.arange(20_000) / rate, rtol=1e-12)
    tau, adev = adev_at(y, rate, math.sqrt(2))
    r_hat = adev * math.sqrt(2) / tau * H**2  # sigma = R tau / sqrt2, deterministic
    np.testing.assert_allclose(r_hat, r, rtol=1e-6)


def test_paper_preset_adds_the_terms_variances():
    """With every term on, the Allan variance at 1 s is the sum of the five (within a few %)."""
    rate = 100.0
    y = simulate_array(PAPER_PRESET, 200_000, rate, seed=16)
    _, adev = adev_at(y, rate, 1.0)
    for got, g in zip(adev, PAPER_PRESET):
        s = g.in_seconds()
        expected = 3 * s["Q"] ** 2 + s["N"] ** 2 + (FLICKER_ADEV_FACTOR * s["B"]) ** 2 + s["K"] ** 2 / 3
        assert abs(got / math.sqrt(expected) - 1) < 0.03


# --- the flicker bank's theory -----------------------------------------------------------------


@pytest.mark.parametrize("x", [1.0, 0.1, 0.01])
def test_ar1_allan_variance_matches_brute_force(x):
    a = math.exp(-x)

    def var_of_sum(m: int) -> float:  # Var(sum of m consecutive samples), unit variance
        i = np.arange(m)
        return float(np.sum(a ** np.abs(i[:, None] - i[None, :])))

    for m in (1, 2, 3, 7, 40):
        brute = (4 * var_of_sum(m) - var_of_sum(2 * m)) / (2 * m * m)
        assert ar1_allan_variance(x, np.array([m]))[0] == pytest.approx(brute, rel=1e-9)


def test_ar1_allan_variance_random_walk_branch_joins_the_exact_form():
    x, m = 1e-7, np.array([9_990.0, 10_010.0])  # m x either side of the 1e-3 switch
    v = ar1_allan_variance(x, m)
    assert v[1] / v[0] == pytest.approx(m[1] / m[0], rel=2e-3)  # ~ (2/3) m x on both sides


def test_flicker_bank_is_flat_over_its_documented_band():
    bank = flicker_bank()
    lo, hi = FLICKER_FLAT_M
    m = np.unique(np.round(np.logspace(np.log10(lo), np.log10(hi), 3000)))
    adev = np.sqrt(bank.allan_variance(m))
    assert np.all(np.abs(adev - 1) < 5e-4)
    assert np.all(bank.weights >= 0)


# --- streaming and seeds ---------------------------------------------------------------------------


CORRELATION = [[1.0, 0.6, 0.2], [0.6, 1.0, 0.3], [0.2, 0.3, 1.0]]


@pytest.mark.parametrize("common", [np.sin, np.linspace(0.0, 1.0, 50_000)])
def test_streaming_in_random_blocks_gives_the_same_numbers(common):
    noises = [GyroNoise(Q=0.001, N=0.3, B=8.0, K=60.0, R=5.0)] * 3
    whole = simulate_array(noises, 50_000, 100.0, seed=3, correlation=CORRELATION, common_mode=common)
    sim = ArraySimulator(noises, 100.0, seed=3, correlation=CORRELATION, common_mode=common)
    rng = np.random.default_rng(0)
    blocks = []
    while sim.samples_done < 50_000:
        blocks.append(sim.next_block(int(min(rng.integers(0, 2_000), 50_000 - sim.samples_done))))
    np.testing.assert_array_equal(np.concatenate(blocks), whole)


def test_the_stream_is_endless():
    sim = ArraySimulator(PAPER_PRESET, 100.0, seed=4)
    for _ in range(5):
        block = sim.next_block(70_000)
    assert block.shape == (70_000, 3) and np.all(np.isfinite(block))
    assert sim.samples_done == 350_000


def test_seeds_reproduce_and_differ():
    a = simulate_array(PAPER_PRESET, 1_000, 100.0, seed=1)
    np.testing.assert_array_equal(a, simulate_array(PAPER_PRESET, 1_000, 100.0, seed=1))
    assert not np.allclose(a, simulate_array(PAPER_PRESET, 1_000, 100.0, seed=2))
    fresh = ArraySimulator(PAPER_PRESET, 100.0)
    block = fresh.next_block(1_000)
    np.testing.assert_array_equal(block, simulate_array(PAPER_PRESET, 1_000, 100.0, seed=fresh.seed))


def test_switching_a_term_on_leaves_the_others_unchanged():
    n_only = simulate_array([GyroNoise(N=0.3)] * 2, 5_000, 100.0, seed=9)
    k_only = simulate_array([GyroNoise(K=60.0)] * 2, 5_000, 100.0, seed=9)
    both = simulate_array([GyroNoise(N=0.3, K=60.0)] * 2, 5_000, 100.0, seed=9)
    np.testing.assert_allclose(both, n_only + k_only, rtol=0, atol=1e-15)


# --- correlation and common mode ---------------------------------------------------------------------


def test_white_noise_correlation_is_applied():
    y = simulate_array([GyroNoise(N=0.3), GyroNoise(N=0.6), GyroNoise(N=0.1)], 100_000, 100.0, 5, CORRELATION)
    np.testing.assert_allclose(np.corrcoef(y.T), CORRELATION, atol=0.015)
    np.testing.assert_allclose(y.std(axis=0), np.array([0.3, 0.6, 0.1]) / 60 * 10, rtol=0.01)


@pytest.mark.parametrize(
    ("matrix", "problem"),
    [
        (np.eye(2), "shape"),
        ([[1.0, 0.5, 0.0], [0.4, 1.0, 0.0], [0.0, 0.0, 1.0]], "symmetric"),
        (2 * np.eye(3), "diagonal"),
        ([[1.0, 0.9, -0.9], [0.9, 1.0, 0.9], [-0.9, 0.9, 1.0]], "positive definite"),
    ],
)
def test_bad_correlation_is_a_data_error(matrix, problem):
    with pytest.raises(DataError, match=problem):
        ArraySimulator([GyroNoise(N=0.3)] * 3, 100.0, correlation=matrix)


def test_common_mode_is_added_to_every_gyro():
    t = np.arange(1_000) / 50.0
    from_callable = simulate_array([GyroNoise()] * 3, 1_000, 50.0, common_mode=lambda t: np.cos(3 * t))
    np.testing.assert_array_equal(from_callable, np.repeat(np.cos(3 * t)[:, None], 3, axis=1))
    values = np.random.default_rng(1).standard_normal(1_000)
    noisy = simulate_array([GyroNoise(N=0.3)] * 2, 1_000, 50.0, seed=2, common_mode=values)
    plain = simulate_array([GyroNoise(N=0.3)] * 2, 1_000, 50.0, seed=2)
    np.testing.assert_allclose(noisy - plain, np.repeat(values[:, None], 2, axis=1), atol=1e-15)


def test_common_mode_problems_are_data_errors():
    sim = ArraySimulator([GyroNoise(N=0.3)], 100.0, common_mode=np.zeros(100))
    sim.next_block(100)
    with pytest.raises(DataError, match="100 samples"):
        sim.next_block(1)
    with pytest.raises(DataError, match="shape"):
        simulate_array([GyroNoise()], 10, 100.0, common_mode=lambda t: np.zeros(3))
    with pytest.raises(DataError, match="non-finite"):
        simulate_array([GyroNoise()], 10, 100.0, common_mode=np.full(10, np.nan))
    with pytest.raises(DataError, match="1-D"):
        ArraySimulator([GyroNoise()], 100.0, common_mode=np.zeros((10, 2)))


# --- parameters ----------------------------------------------------------------------------------------


def test_paper_preset_is_table_1_with_q_0001_and_no_ramp():
    assert [g.N for g in PAPER_PRESET] == [0.355, 0.315, 0.314]
    assert [g.B for g in PAPER_PRESET] == [10.318, 7.790, 8.533]
    assert [g.K for g in PAPER_PRESET] == [52.323, 120.310, 61.357]
    assert all(g.Q == 0.001 and g.R == 0.0 for g in PAPER_PRESET)


def test_units_in_seconds():
    s = GyroNoise(Q=1.0, N=60.0, B=3600.0, K=3600.0**1.5, R=3600.0**2).in_seconds()
    assert s == pytest.approx({"Q": 1.0, "N": 1.0, "B": 1.0, "K": 1.0, "R": 1.0})


@pytest.mark.parametrize("bad", [{"N": -1.0}, {"B": float("nan")}, {"K": float("inf")}, {"Q": "0.1"}])
def test_bad_coefficients_are_data_errors(bad):
    with pytest.raises(DataError, match=next(iter(bad))):
        GyroNoise(**bad)


def test_bad_arguments_are_data_errors():
    with pytest.raises(DataError, match="samples"):
        simulate_array(PAPER_PRESET, -1, 100.0)
    with pytest.raises(DataError, match="rate"):
        simulate_array(PAPER_PRESET, 10, 0.0)
    with pytest.raises(DataError, match="seed"):
        simulate_array(PAPER_PRESET, 10, 100.0, seed=-1)
    with pytest.raises(DataError, match="GyroNoise"):
        simulate_array([], 10, 100.0)
    assert simulate_array(PAPER_PRESET, 0, 100.0).shape == (0, 3)
