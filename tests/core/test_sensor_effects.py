"""The simulator's real-sensor effects: output filters, ADC rounding, Markov noise, drift (issue 12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator, GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.errors import DataError

RATE = 100.0
ALL = SensorEffects(
    lowpass_hz=15.0,
    moving_average=3,
    lsb=0.01,
    markov_sigma=0.01,
    markov_tau_s=0.5,
    warmup_deg_s=0.1,
    cycle_deg_s=0.02,
)


def test_no_effects_leave_the_presets_bit_for_bit():
    plain = simulate_array(PAPER_PRESET, 20_000, RATE, seed=9)
    assert np.array_equal(plain, simulate_array(PAPER_PRESET, 20_000, RATE, seed=9, effects=SensorEffects()))
    # the effects draw from their own seed: the terms' numbers stay those of the preset
    marked = simulate_array(PAPER_PRESET, 20_000, RATE, seed=9, effects=SensorEffects(warmup_deg_s=1.0))
    t = np.arange(20_000) / RATE
    np.testing.assert_allclose(
        marked - plain, np.repeat(-np.expm1(-t / 600.0)[:, None], 3, axis=1), atol=1e-12
    )


def test_blocks_of_any_length_give_the_same_numbers():
    sim = ArraySimulator(PAPER_PRESET, RATE, seed=5, effects=ALL)
    blocks = np.vstack([sim.next_block(n) for n in (1, 7, 500, 9492)])
    assert np.array_equal(blocks, simulate_array(PAPER_PRESET, 10_000, RATE, seed=5, effects=ALL))


def test_rounding_to_the_adc_step():
    data = simulate_array([GyroNoise(N=0.3)], 5000, RATE, seed=1, effects=SensorEffects(lsb=0.061))
    counts = data / 0.061
    assert np.allclose(counts, np.round(counts), atol=1e-9) and np.unique(np.round(counts)).size > 5


def test_one_pole_filter_keeps_the_white_level_and_cuts_the_short_taus():
    # y = a y + (1 - a) x: var ratio (1 - a) / (1 + a); the Allan deviation keeps N at long tau
    effects = SensorEffects(lowpass_hz=5.0)
    x = simulate_array([GyroNoise(N=0.3)], 200_000, RATE, seed=2)[:, 0]
    y = simulate_array([GyroNoise(N=0.3)], 200_000, RATE, seed=2, effects=effects)[:, 0]
    a = math.exp(-2 * math.pi * 5.0 / RATE)
    assert y.var() / x.var() == pytest.approx((1 - a) / (1 + a), rel=0.02)
    ax, ay = allan_deviation(x, RATE), allan_deviation(y, RATE)
    assert ay.adev[0] < 0.5 * ax.adev[0]
    assert ay.adev[10] == pytest.approx(ax.adev[10], rel=0.05)


def test_markov_noise_follows_ieee_952():
    sigma, tc = 0.02, 0.5
    y = simulate_array(
        [GyroNoise()], 400_000, RATE, seed=3, effects=SensorEffects(markov_sigma=sigma, markov_tau_s=tc)
    )
    assert y.std() == pytest.approx(sigma, rel=0.05)
    allan = allan_deviation(y[:, 0], RATE)
    x = allan.tau / tc
    avar = sigma**2 * 2 / x * (1 - (3 - 4 * np.exp(-x) + np.exp(-2 * x)) / (2 * x))
    # the continuous-time formula; at m = 1, 2 the sampled process differs (point samples, not averages)
    good = (allan.tau >= 0.04) & (allan.tau < 30)
    np.testing.assert_allclose(allan.adev[good], np.sqrt(avar[good]), rtol=0.1)


def test_bad_effects_are_data_errors():
    for kwargs in ({"lowpass_hz": 0.0}, {"moving_average": 0}, {"lsb": -1.0}, {"markov_sigma": float("nan")}):
        with pytest.raises(DataError, match="sensor effect"):
            SensorEffects(**kwargs)
