"""Tones on the MIMU4444's static stretches (../shared/realdata/mimu4444, MIT, (c) 2021 Håkan Carlsson).

The board's MPU-9150 gyros carry real lines (IMU 8's y axis at 10.25 Hz, 13 times its neighbourhood in
every stretch; IMU 2's z at 10.25 Hz and IMU 3's z at 19 Hz up to 140 times): a tone found there is
found again in the other stretches of the same channel, which noise would not do.
"""

from __future__ import annotations

import pytest
from mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, RATE_HZ, gyro_counts, static_segments

from vgyro_gui.core.tones import find_tones

pytestmark = pytest.mark.skipif(not MIMU_DIR.is_dir(), reason="../shared/realdata/mimu4444 is not here")


def test_the_tones_found_recur_across_the_static_stretches():
    rates = gyro_counts() * GYRO_LSB_DEG_S
    segments = static_segments()
    isolated = total = 0
    for imu in range(8):
        for axis in range(3):
            found = [
                [t.frequency_hz for t in find_tones(rates[a : b + 1, imu, axis], RATE_HZ)]
                for a, b in segments
            ]
            for k, tones in enumerate(found):
                others = [f for j, fs in enumerate(found) if j != k for f in fs]
                for f in tones:
                    total += 1
                    isolated += sum(abs(f - h) < 0.5 for h in others) < 2
            if (imu, axis) == (7, 1):
                assert sum(any(abs(f - 10.25) < 0.5 for f in fs) for fs in found) >= 18
    # one false tone per hundred spectra of noise: 480 spectra, about 5; real lines recur
    assert isolated <= 0.05 * total
