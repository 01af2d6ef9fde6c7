"""Motion: found on real turns between static stretches and on simulated ones, never on static records."""

from __future__ import annotations

import numpy as np
import pytest
from mimu4444 import MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.core.gridded import static_only
from vgyro_gui.core.motion import MOTION_SIGMAS, find_motion
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array

TRIM_S = 1.0  # exp_1_static_segments.csv trims 1 s at each end of every static stretch


@pytest.fixture(scope="module")
def mimu() -> np.ndarray:
    if not MIMU_DIR.is_dir():
        pytest.skip(f"real data not found at {MIMU_DIR}")
    return gyro_counts().reshape(-1, 24) / 16.4


def test_the_turns_of_the_real_board_are_found_within_a_second_of_the_static_edges(mimu):
    motion = find_motion(mimu, RATE_HZ)
    segments = static_segments()
    moving = motion.moving()
    for first, last in segments:  # no static sample taken for motion
        assert not moving[first : last + 1].any()
    starts, stops = motion.starts / RATE_HZ, (motion.stops - 1) / RATE_HZ
    for (_, end), (begin, _) in zip(segments[:-1], segments[1:]):
        rest_ends, rest_starts = (end + 1) / RATE_HZ + TRIM_S, begin / RATE_HZ - TRIM_S  # untrimmed
        inside = np.flatnonzero((starts > end / RATE_HZ) & (stops < begin / RATE_HZ))
        assert inside.size >= 1, f"no motion between t = {end / RATE_HZ:.1f} and {begin / RATE_HZ:.1f} s"
        assert abs(starts[inside[0]] - rest_ends) <= 1.0
        assert abs(stops[inside[-1]] - rest_starts) <= 1.0
    assert motion.peaks.max() > 100.0  # deg/s: turns, not noise


def test_the_real_static_stretches_alone_have_no_motion(mimu):
    for first, last in static_segments():
        assert find_motion(mimu[first : last + 1], RATE_HZ).count == 0


def _simulated(samples: int, seed: int) -> np.ndarray:
    noise = GyroNoise(Q=1e-4, N=0.2, K=2.0)  # white, quantization and a drifting bias
    return simulate_array([noise] * 3, samples, 100.0, seed=seed)


def test_simulated_turns_are_found_within_a_second_and_none_on_the_static_record():
    data = _simulated(30_000, seed=7)  # 5 min at 100 Hz
    assert find_motion(data, 100.0).count == 0
    t = np.arange(len(data)) / 100.0
    turns = [(60.0, 63.0, 30.0, 0), (150.0, 150.5, -90.0, 1), (250.0, 260.0, 2.0, 2)]  # s, s, deg/s, gyro
    for start, stop, peak, gyro in turns:  # a smooth rate profile: half a sine
        inside = (t >= start) & (t < stop)
        data[inside, gyro] += peak * np.sin(np.pi * (t[inside] - start) / (stop - start))
    motion = find_motion(data, 100.0)
    assert motion.count == len(turns)
    for (start, stop, peak, gyro), a, b, found, g in zip(
        turns, motion.starts, motion.stops, motion.peaks, motion.peak_gyros
    ):
        assert abs(t[a] - start) < 1.0 and abs(t[b - 1] - stop) < 1.0
        assert g == gyro and found == pytest.approx(abs(peak), rel=0.2)


def test_a_short_burst_far_beyond_the_noise_is_motion_and_a_lone_spike_is_not():
    rng = np.random.default_rng(3)
    data = rng.normal(0.0, 0.35, (100_000, 3))
    data[50_000:50_011, 0] += 17.0 * np.sin(np.arange(11) * 2.2)  # a knock: 11 samples, +-17 deg/s
    data[80_000, 1] += 30.0  # one spike
    motion = find_motion(data, 100.0)
    assert motion.count == 1 and 49_995 <= motion.starts[0] <= 50_001 and motion.stops[0] <= 50_015
    assert motion.peaks[0] > MOTION_SIGMAS * 0.35


def test_the_static_only_grid_keeps_the_rests_each_with_its_own_mean_removed():
    rng = np.random.default_rng(4)
    data = rng.normal(0.0, 0.1, (3_000, 2))
    data[1_000:2_000] += 50.0  # a constant-rate turn: motion
    data[2_000:] += 0.3  # a rest at another orientation: another bias
    motion = find_motion(data, 100.0)
    assert [(int(a), int(b)) for a, b in zip(motion.starts, motion.stops)] == [(1_000, 2_000)]
    out = static_only(data, np.arange(len(data)), motion)
    assert np.isnan(out[1_000:2_000]).all() and np.isfinite(out[:1_000]).all()
    np.testing.assert_allclose(np.nanmean(out[:1_000], axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.nanmean(out[2_000:], axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(out[2_000:], data[2_000:] - data[2_000:].mean(axis=0))
