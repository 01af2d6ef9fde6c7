"""Fusion of a real array with gaps: the MIMU4444 board's static stretches (eight MPU-9150 z gyros at
62.5 Hz, 19 stretches, 12.5 % NaN rows where it was turned; Osmium MIMU4444, MIT licence, (c) 2021
Hakan Carlsson, ``../shared/realdata/mimu4444``). Skipped when the recording is absent."""

from __future__ import annotations

import numpy as np
import pytest
from mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse


@pytest.fixture(scope="module")
def static_z() -> np.ndarray:
    """The eight z rates (N, 8) deg/s from the first static sample to the last, NaN rows outside the
    static stretches, each stretch's mean removed per gyro (its orientation's g-sensitivity and Earth
    rate). IMUs 2, 4, 6, 8 sit on the bottom side: their z is negated."""
    if not MIMU_DIR.is_dir():
        pytest.skip(f"real data not found at {MIMU_DIR}")
    z = gyro_counts()[:, :, 2] * GYRO_LSB_DEG_S
    z[:, 1::2] *= -1.0
    segments = static_segments()
    first = segments[0][0]
    out = np.full((segments[-1][1] + 1 - first, 8), np.nan)
    for a, b in segments:
        out[a - first : b + 1 - first] = z[a : b + 1] - z[a : b + 1].mean(axis=0)
    return out


def test_the_full_model_without_bias_instability_is_vg1_on_a_gapped_real_array(static_z):
    """No gyro's B is identified on these short stretches, so the full model's Gauss-Markov states are off
    and it is the conventional model at VG1's bandwidth: the same output as VG1. (Its omega step once
    came from a crossing made of rounding at 4e-12 deg/s and its 1-sigma was 12x below VG1's.)"""
    assert np.isnan(static_z).all(axis=1).mean() > 0.1  # the gaps are there
    result = fuse(static_z, RATE_HZ, options=FusionOptions(keep_outputs=True, keep_further=True))
    assert all(state.b_deg_h is None for state in result.comparison.gauss_markov)
    full, vg1 = result.outputs["full_model"], result.vg1
    assert np.array_equal(np.isnan(full), np.isnan(vg1))
    assert np.nanmax(np.abs(full - vg1)) <= 1e-8 * np.nanstd(vg1)
    assert result.metrics["full_model"].std == pytest.approx(result.metrics["vg1"].std, rel=1e-6)
