"""Honest fused levels: an ARW level only where the output's own curve is white, a BI level only at a
real minimum (else None with the reason); the comparison's low-passes start steady; a short warm-up
says so."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.fusion.bandwidth import LowPass
from vgyro_gui.core.fusion.comparison import SteadyLowPass
from vgyro_gui.core.fusion.diagnosis import warmup_note
from vgyro_gui.core.fusion.metrics import WHITE_SLOPE_TOLERANCE, OutputMetrics, levels
from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array

RATE = 100.0


def _slope(allan, tau):
    """Local slope an octave either side of ``tau`` on the octave grid."""
    i = int(np.argmin(np.abs(allan.tau - tau)))
    return math.log(allan.adev[i + 1] / allan.adev[i - 1]) / math.log(allan.tau[i + 1] / allan.tau[i - 1])


def test_white_noise_gives_its_n_at_1_s_on_the_half_slope_line():
    x = simulate_array([GyroNoise(N=0.3)], 360_000, RATE, seed=2)[:, 0]
    allan = allan_deviation(x, RATE, confidence=False)
    n, n_tau, _, _, note = levels(allan, None)
    assert n_tau == pytest.approx(1.28) and n == pytest.approx(0.3, rel=0.05)
    assert abs(_slope(allan, n_tau) + 0.5) <= WHITE_SLOPE_TOLERANCE
    assert "no ARW level" not in note


def test_a_drifting_output_has_no_arw_level_and_says_why():
    x = np.cumsum(np.random.default_rng(3).normal(0.0, 1e-3, 200_000))  # a random walk: slope +1/2
    n, n_tau, _, _, note = levels(allan_deviation(x, RATE, confidence=False), None)
    assert n is None and n_tau is None and note.startswith("no ARW level: its Allan deviation is not white")


def test_the_bi_level_only_at_a_real_minimum():
    white = simulate_array([GyroNoise(N=0.3)], 100_000, RATE, seed=4)[:, 0]
    *_, b, b_tau, note = levels(allan_deviation(white, RATE, confidence=False), None)
    assert b is None and b_tau is None and "still falls at the longest tau" in note
    floor = simulate_array([GyroNoise(N=0.3, K=10.0)], 360_000, RATE, seed=4)[:, 0]  # white, then walk
    allan = allan_deviation(floor, RATE, confidence=False)
    *_, b, b_tau, note = levels(allan, None)
    j = int(np.flatnonzero(allan.tau == b_tau)[0])
    assert allan.adev[j - 1] > allan.adev[j] < allan.adev[j + 1] and "bias-instability" not in note


@pytest.mark.parametrize(
    ("noises", "bandwidth_hz", "fewest_read"),
    [
        (PAPER_PRESET, None, 0),  # 2 min: the VGs' 1 / bandwidth beyond the record's taus
        ([GyroNoise(N=0.5, K=0.05)] * 3, 1.0, 4),  # white gyros, every output white from 1 s
    ],
)
def test_every_fused_level_is_none_with_a_reason_or_read_on_the_white_line(noises, bandwidth_hz, fewest_read):
    data = simulate_array(noises, 12_000, RATE, seed=9)
    result = fuse(data, RATE, options=FusionOptions(dynamic=False, bandwidth_hz=bandwidth_hz))
    read = 0
    for key, m in result.metrics.items():
        if m.arw_deg_rh is None:
            assert m.note.startswith("no ARW"), key
            continue
        read += 1
        allan = result.allan[key]
        assert m.arw_tau_s >= max(1.0, 1.0 / m.bandwidth_hz if m.bandwidth_hz else 1.0) * (1 - 1e-9)
        assert abs(_slope(allan, m.arw_tau_s) + 0.5) <= WHITE_SLOPE_TOLERANCE, key
        i = int(np.flatnonzero(allan.tau == m.arw_tau_s)[0])
        assert m.arw_deg_rh == pytest.approx(allan.adev[i] * math.sqrt(allan.tau[i]) * 60.0)
    assert len(result.metrics) >= 6 and read >= fewest_read


def test_the_steady_low_pass_has_the_steady_spread_from_its_first_sample():
    rng = np.random.default_rng(6)
    hz, samples, records = 1.0, 400, 400  # time constant 16 samples at 100 Hz
    steady, plain = np.empty((records, samples)), np.empty((records, samples))
    for r in range(records):
        x = rng.normal(0.0, 1.0, samples)
        steady[r], plain[r] = SteadyLowPass(hz, RATE).update(x), LowPass(hz, RATE).update(x)
    a = LowPass(hz, RATE).alpha
    expected = math.sqrt(a / (2 - a))  # the steady output's std for unit white input
    assert np.std(steady[:, :5], axis=0) == pytest.approx(np.full(5, expected), rel=0.15)
    assert np.all(np.std(plain[:, :5], axis=0) > 2 * expected)  # started from a raw sample
    assert np.std(steady[:, -50:]) == pytest.approx(expected, rel=0.1)


def test_a_warm_up_short_for_an_outputs_time_constant_says_so():
    def metrics(bandwidth_hz):
        return OutputMetrics(1.0, None, None, None, None, bandwidth_hz)

    result = SimpleNamespace(
        warmup_samples=300,
        rate_hz=RATE,
        metrics={"mean": metrics(None), "vg1": metrics(0.01), "x": metrics(5.0)},
    )
    note = warmup_note(result)  # 3 s against vg1's 15.9 s time constant
    assert note.startswith("the warm-up (3 s) is shorter than 3 time constants of vg1 (15.9 s)")
    assert "mean" not in note and "x (" not in note
    result.warmup_samples = 6000  # 60 s: more than 3 x 15.9 s
    assert warmup_note(result) == ""
