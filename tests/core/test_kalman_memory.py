"""The Kalman engines' memory does not grow with the record (issue 32, item 2): a channel streams a
record through the batch engine in blocks of SEGMENT samples, so beyond its output column (8 bytes a
sample) its peak is the same for a record 4x longer, with and without gaps (tracemalloc; numpy reports
its arrays to it). Measured: 20-33 MB above the output on 2^19 and 2^21 samples of the fusion's VG2 and
7-state comparison filters, the same to 0.1 MB for both lengths; up to ~110 MB a block on a filter whose
every piece between gaps fails the gain interpolation down to 8 steps (gain_interpolation.refined_gains
holds each level's gains)."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from test_kalman import _noise

from vgyro_gui.core.fusion.channels import KalmanChannel, run_channel
from vgyro_gui.core.fusion.models import conventional_model
from vgyro_gui.core.kalman.filter import SEGMENT

MB = 1 << 20


def peak_above_output(model, data: np.ndarray) -> float:
    """The traced peak of running ``data`` through a Kalman channel, less its output column, bytes."""
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        run_channel(KalmanChannel(model), data)
        return tracemalloc.get_traced_memory()[1] - before - data.shape[0] * 8
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("gaps", [False, True])
def test_the_engine_peak_does_not_grow_with_the_record(gaps):
    model = conventional_model(*_noise(), 0.01)  # VG1's model
    rng = np.random.default_rng(35)
    block = rng.standard_normal((SEGMENT, 3)) * 0.05
    if gaps:
        block[rng.choice(SEGMENT, SEGMENT // 100, replace=False)] = np.nan
    short = peak_above_output(model, block)
    long = peak_above_output(model, np.tile(block, (4, 1)))  # 4x the samples, each block's work alike
    assert long < 64 * MB  # one block's work: gains, covariances and states of SEGMENT samples
    assert long < short + 1 * MB  # measured: the same to 0.1 MB
