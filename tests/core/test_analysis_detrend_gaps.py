"""The analysis detrends each gyro over its present samples at their own times (as the fusion does,
``core.preprocess.detrend_present``): a gap shifts nothing. Fitted with the gap closed up, a linear
drift across a 10 s gap left a step of the drift's 10 s in the rate the Allan deviation read."""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.analysis import AnalysisSettings, analysed_gyros
from vgyro_gui.core.recording import Recording
from vgyro_gui.io.gaps import find_gaps


def test_a_linear_drift_across_a_gap_is_taken_out_whole():
    rate = 100.0
    rows = np.r_[np.arange(0, 3000), np.arange(4000, 7000)]  # a 10 s gap in the middle
    t = rows / rate
    noise = np.random.default_rng(3).normal(scale=0.01, size=(rows.size, 2))
    gyros = noise + 0.05 * t[:, None]  # 0.05 deg/s per s: 0.5 deg/s over the gap
    rec = Recording(path=None, t=t, gyros=gyros, names=("a", "b"), rate_hz=rate, gaps=find_gaps(t))
    data, _ = analysed_gyros(rec, AnalysisSettings(detrend_order=1))
    present = ~np.isnan(data[:, 0])
    assert present.sum() == rows.size
    np.testing.assert_allclose(data[present], noise - noise.mean(axis=0), atol=5e-4)
