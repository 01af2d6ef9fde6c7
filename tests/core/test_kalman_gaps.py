"""The gap engine (core.kalman.gaps): blocks with missing rows and NaN cells give filterpy's row-by-row
states, variances and innovations, whatever the pattern of gaps (single rows, bursts, gaps back to back,
at the start and the end of a block, next to rows with NaN cells), from P0 and from a converged filter."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy_reference import filterpy_with_gaps
from test_kalman import arma_matrices, conventional_matrices, gyro_data, relative_difference

from vgyro_gui.core.kalman.filter import StreamingFilter, run_filter


def _random_gaps(Z: np.ndarray, seed: int) -> np.ndarray:
    """1 % single missing rows, bursts of 2-150 rows, a gap at the start and at the end, gaps one row
    apart and back to back, and NaN cells (one or two gyros), some next to missing rows."""
    rng = np.random.default_rng(seed)
    Z = Z.copy()
    rows = len(Z)
    Z[rng.choice(rows, rows // 100, replace=False)] = np.nan
    for start in rng.choice(rows - 150, 4, replace=False):
        Z[start : start + rng.integers(2, 150)] = np.nan
    Z[:3] = np.nan
    Z[-5:] = np.nan
    middle = rows // 2
    Z[middle : middle + 7] = np.nan
    Z[middle + 8] = np.nan  # one measured row between two gaps
    Z[middle + 9 : middle + 11] = np.nan  # back to back with the last
    for row in rng.choice(rows, rows // 200, replace=False):
        Z[row, rng.choice(3, rng.integers(1, 3), replace=False)] = np.nan
    Z[middle + 11, 1] = np.nan  # NaN cell right after a gap
    return Z


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
@pytest.mark.parametrize("seed", [1, 2])
def test_gapped_block_equals_filterpy_row_by_row(make_model, seed):
    model = make_model()
    Z = _random_gaps(gyro_data(4000, seed=seed), seed)
    kf, states, covariances = filterpy_with_gaps(model, Z)
    result = run_filter(model, Z)
    assert relative_difference(result.x, states) < 1e-9
    np.testing.assert_allclose(result.P_diag, np.diagonal(covariances, axis1=1, axis2=2), rtol=1e-9)
    np.testing.assert_allclose(result.P, kf.P, rtol=1e-9, atol=1e-12 * np.abs(kf.P).max())
    previous = np.vstack([model.x0[None], states[:-1]])
    np.testing.assert_allclose(result.innovations, Z - previous @ (model.H @ model.F).T, atol=1e-12)


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_gaps_after_the_gain_has_converged_however_the_stream_is_split(make_model):
    # the filter reaches its converged gain on the clean part, then meets the gaps
    model = make_model()
    Z = gyro_data(16_000, seed=7)
    Z[12_000:] = _random_gaps(Z[12_000:], 3)
    _, states, _ = filterpy_with_gaps(model, Z)
    stream = StreamingFilter(model)
    assert relative_difference(stream.update(Z[:12_000]), states[:12_000]) < 1e-9
    got = np.concatenate([stream.update(Z[a : a + 1500]) for a in range(12_000, 16_000, 1500)])
    assert relative_difference(got, states[12_000:]) < 1e-9


def test_a_block_of_missing_rows_only_predicts():
    model = arma_matrices()
    Z = gyro_data(600, seed=5)
    Z[100:] = np.nan
    _, states, covariances = filterpy_with_gaps(model, Z)
    result = run_filter(model, Z)
    np.testing.assert_allclose(result.x[100:], states[100:], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(result.P, covariances[-1], rtol=1e-9)
