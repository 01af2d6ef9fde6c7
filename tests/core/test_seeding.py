"""The default slope-fit ranges (core.noise.seeding) land where each term dominates the joint model:
checked against the simulator's truth on 2.5 h and 24 h records at the paper's levels, and against
the joint fit on the real MPU-9150 static stretches."""

from __future__ import annotations

import numpy as np
import pytest
from mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.core.analysis import analyze_array, analyze_gyro
from vgyro_gui.core.noise.seeding import DOMINANT_SHARE, seeded_ranges, term_shares
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

SYMBOL = {"quantization": "Q", "angle_random_walk": "N", "bias_instability": "B", "rate_random_walk": "K"}


def window_share(gyro, segment) -> float:
    """The term's smallest share of the joint model's variance at the range's ends."""
    return float(term_shares(gyro.joint, np.array([segment.tau_min, segment.tau_max]))[segment.term].min())


def assert_reads(value: float, sigma: float, true: float, share: float, what: str) -> None:
    """A single-slope fit reads the whole variance as its term: from the true value (3 sigma below)
    to true / sqrt(share) (3 sigma above), never elsewhere."""
    assert true - 3 * sigma <= value <= true / np.sqrt(share) + 3 * sigma, (what, value, sigma, true, share)


def check_against_truth(gyros, truths) -> set[str]:
    fitted = set()
    for gyro, truth in zip(gyros, truths):
        ranges, fits = seeded_ranges(gyro)
        for segment, fit in zip(gyro.segments, gyro.range_fits):
            assert gyro.joint.terms[segment.term].identified
            assert ranges[segment.term] == segment and segment.enabled and fits[segment.term] is fit
            share = window_share(gyro, segment)
            assert share >= DOMINANT_SHARE
            c = fit.coefficient
            assert_reads(c.value, c.sigma, getattr(truth, SYMBOL[segment.term]), share, (gyro.name, segment))
            fitted.add(f"{gyro.name}.{SYMBOL[segment.term]}")
    return fitted


def test_a_2_5_h_record_gets_every_gyros_n_and_fits_that_read_the_true_levels():
    rate = 10.0
    data = simulate_array(PAPER_PRESET, int(2.5 * 3600 * rate), rate, seed=2)
    analysis = analyze_array(data, rate, ["g1", "g2", "g3"])
    fitted = check_against_truth(analysis.gyros, PAPER_PRESET)
    # before: no N for any gyro, g1 only B = 22.7 (true 10.3), g3 only K = 88 (true 61)
    assert {"g1.N", "g2.N", "g3.N", "g1.B"} <= fitted
    for gyro in analysis.gyros:
        ranges, _ = seeded_ranges(gyro)
        assert set(ranges) == set(gyro.joint.terms.to_dict())
        assert not ranges["rate_ramp"].enabled  # R = 0: the joint fit bounds it, no fit is seeded


def test_a_24_h_record_gets_n_b_and_k_near_the_truth():
    rate = 10.0
    truth = PAPER_PRESET[0]
    data = simulate_array((truth,), int(24 * 3600 * rate), rate, seed=1)
    gyro = analyze_gyro(data[:, 0], rate, "g1")
    assert {"g1.N", "g1.B", "g1.K"} <= check_against_truth([gyro], [truth])  # before: only K


@pytest.mark.skipif(not MIMU_DIR.is_dir(), reason="../shared/realdata/mimu4444 is not here")
def test_real_mpu9150_static_stretches_get_fits_that_agree_with_the_joint_fit():
    counts = gyro_counts()
    terms = set()
    for first, last in static_segments()[:2]:
        for imu in (0, 3):
            for axis in range(3):
                gyro = analyze_gyro(counts[first : last + 1, imu, axis] * GYRO_LSB_DEG_S, RATE_HZ, "g")
                for segment, fit in zip(gyro.segments, gyro.range_fits):
                    joint = gyro.joint.terms[segment.term]
                    sigma = max(fit.coefficient.sigma, joint.sigma)
                    assert_reads(
                        fit.coefficient.value, sigma, joint.value, window_share(gyro, segment), segment
                    )
                    terms.add(segment.term)
    assert "angle_random_walk" in terms
