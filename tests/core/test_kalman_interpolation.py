"""The batch engine's interpolated gains (core.kalman.gain_interpolation) on a slowly converging model
like VG2: used where the gain is smooth, within their tolerance of the exact per-step gains at every
step, and the states equal to the exact per-step path and to filterpy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import block_diag
from test_kalman import _noise, arma_matrices, filterpy_filter, gyro_data, relative_difference

from vgyro_gui.core.fusion.full_model import GM_PEAK_X, GaussMarkovState, full_model
from vgyro_gui.core.kalman.fast import FilterEngine
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel, StreamingFilter, run_filter
from vgyro_gui.core.kalman.gain_interpolation import (
    INTERPOLATION_TOLERANCE,
    MIN_LOG2_LENGTH,
    interpolated_gains,
    refined_gains,
)

PERIOD = 0.01  # s


def slow_arma_matrices() -> LinearGaussianModel:
    """A 6-state ARMA(2,1) model like the 8 h VG2's: the AR root 1.8e-6 inside the unit circle (a time
    constant of ~5.6e5 samples), so the gain still changes after millions of samples."""
    rrw, arw, omega_var = _noise()
    slow, fast = 1.0 - 1.8e-6, -0.0011
    F = np.eye(6)
    F[3:, 3:] = [[slow + fast, 1, 0], [-slow * fast, 0, 0], [0, 0, 1]]
    G = np.zeros((6, 6))
    G[:3, :3] = PERIOD * np.eye(3)
    G[3:, 3:] = [[1, 0, 0], [-0.5678, 0, 0], [0, 0, PERIOD]]
    return LinearGaussianModel(
        F=F,
        G=G,
        Q=block_diag(rrw, 2.3e-10, 2.3e-10, omega_var),
        H=np.hstack([np.eye(3), np.tile([1.0, 0.0, 1.0], (3, 1))]),
        R=arw,
        x0=np.zeros(6),
        P0=1e-4 * np.eye(6),
    )


def engine_blocks(
    model: LinearGaussianModel, Z: np.ndarray, interpolate: bool
) -> tuple[np.ndarray, int, int]:
    """States over ``Z`` in SEGMENT blocks through the engine (as StreamingFilter while the gain has not
    converged), and how many samples had their own gain and how many a per-step Riccati gain."""
    engine = FilterEngine(model, interpolate)
    x, P, own, riccati, states = model.x0, model.P0, 0, 0, []
    for start in range(0, Z.shape[0], SEGMENT):
        result = engine.block(x, P, Z[start : start + SEGMENT])
        x, P = result.x[-1], result.P
        own, riccati = own + result.exact_steps, riccati + result.riccati_steps
        states.append(result.x)
    return np.concatenate(states), own, riccati


def test_slow_model_runs_interpolated_and_equals_the_exact_per_step_path():
    model, Z = slow_arma_matrices(), gyro_data(4 * SEGMENT, seed=21)
    states, own, riccati = engine_blocks(model, Z, interpolate=True)
    exact, own_exact, riccati_exact = engine_blocks(model, Z, interpolate=False)
    assert own == own_exact == Z.shape[0]  # the gain never converges: every sample has its own gain
    assert riccati_exact == Z.shape[0]
    assert riccati < 0.05 * Z.shape[0]  # ... and all but the transient's are interpolated
    assert relative_difference(states, exact) < 1e-10


def extended_precision_filter(model: LinearGaussianModel, Z: np.ndarray) -> np.ndarray:
    """The textbook filter (predict, then update in the Joseph form) in numpy's long double (80-bit
    on x86-64: 11 more bits than double), the reference with rounding well below the engine's."""
    wide = np.longdouble
    F, W, H, R = (np.asarray(a, dtype=wide) for a in (model.F, model.state_noise, model.H, model.R))
    x, P = np.asarray(model.x0, dtype=wide), np.asarray(model.P0, dtype=wide)
    eye, states = np.eye(model.n_states, dtype=wide), np.empty((Z.shape[0], model.n_states))
    for k, z in enumerate(np.asarray(Z, dtype=wide)):
        x, P = F @ x, F @ P @ F.T + W
        K = _solve(H @ P @ H.T + R, H @ P).T
        x = x + K @ (z - H @ x)
        A = eye - K @ H
        P = A @ P @ A.T + K @ R @ K.T
        P = (P + P.T) / 2
        states[k] = x
    return states


def _solve(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """S^-1 B by Gauss-Jordan elimination (S symmetric positive definite: no pivoting needed), in the
    dtype of S (numpy's linalg has no long double)."""
    work = np.concatenate([S, B], axis=1)
    for j in range(S.shape[0]):
        work[j] /= work[j, j]
        for i in range(S.shape[0]):
            if i != j:
                work[i] -= work[i, j] * work[j]
    return work[:, S.shape[0] :]


def test_slow_model_equals_an_extended_precision_filter():
    """As close to the 80-bit filter as the per-step path is, to a few 1e-11 of each state's std."""
    assert np.finfo(np.longdouble).nmant > np.finfo(np.float64).nmant
    model, Z = slow_arma_matrices(), gyro_data(20_000, seed=25)
    reference = extended_precision_filter(model, Z)
    interpolated, _, riccati = engine_blocks(model, Z, interpolate=True)
    exact, _, _ = engine_blocks(model, Z, interpolate=False)
    assert riccati < 6000
    assert relative_difference(interpolated, reference) < 1e-10
    assert relative_difference(interpolated, reference) < 2 * relative_difference(exact, reference) + 2e-11


def test_slow_model_equals_filterpy():
    model, Z = slow_arma_matrices(), gyro_data(40_000, seed=22)
    # interpolated after the transient from P0 (~4,400 samples)
    assert engine_blocks(model, Z, interpolate=True)[2] < 6000
    result = run_filter(model, Z)
    states, P, variances = filterpy_filter(model, Z)
    assert relative_difference(result.x, states) < 1e-9
    np.testing.assert_allclose(result.P, P, rtol=1e-9, atol=1e-12 * np.abs(P).max())
    np.testing.assert_allclose(result.P_diag, variances, rtol=1e-9)


@pytest.mark.parametrize(
    ("make_model", "transient"),
    [(slow_arma_matrices, False), (lambda: arma_matrices(P0_scale=1.0, process_scale=1e4), True)],
)
def test_accepted_interpolated_gains_are_within_tolerance_at_every_step(make_model, transient):
    """Against the per-step Riccati recursion, at every step of every chunk the check accepted; a fast
    transient (large P0 and process noise) must be rejected where the gain moves quickly.

    The per-step recursion has rounding of its own: after many Joseph steps from the chunk start it
    drifts from the doubling maps' checkpoints (up to ~1.3e-11 of the largest gain at a node, in the
    converged tail of the second model). So the bound is the tolerance plus twice the recursion's own
    largest drift at the four nodes inside the chunk, where the interpolation equals the checkpoints.
    """
    model = make_model()
    engine = FilterEngine(model)
    X_first = engine.advance(engine.predicted(model.P0), 0 if transient else 20_000)
    log2_length, chunks = engine._chunking(SEGMENT)
    starts = engine.chunk_starts(X_first, log2_length, chunks)
    half = engine.doubling_map(log2_length - 1).apply(starts)
    gains, smooth = interpolated_gains(engine, starts, half, log2_length)
    exact, _ = engine.riccati_pass(starts, 1 << log2_length)
    scale = np.abs(exact).max(axis=(0, 2, 3))  # the largest entry of each chunk's gains
    error = np.abs(gains - exact).max(axis=(2, 3)) / scale  # (L, C)
    node_drift = error[:: 1 << (log2_length - 2)].max(axis=0)
    assert smooth.any()
    assert np.all(error.max(axis=0)[smooth] <= INTERPOLATION_TOLERANCE + 2 * node_drift[smooth])
    if transient:
        assert not smooth[:4].any()  # the first chunks' gains change fast
        assert error[:, ~smooth].max() > 1e3 * INTERPOLATION_TOLERANCE
    else:
        assert smooth.all()
        assert error.max() <= INTERPOLATION_TOLERANCE


def test_streaming_equals_batch_for_any_split_of_a_slow_model():
    model, Z = slow_arma_matrices(), gyro_data(150_000, seed=23)
    batch = run_filter(model, Z).x
    cuts = np.sort(np.random.default_rng(24).choice(np.arange(1, 150_000), size=7, replace=False))
    stream = StreamingFilter(model)
    streamed = np.concatenate([stream.update(part) for part in np.split(Z, cuts)])
    assert relative_difference(streamed, batch) < 1e-10


def comparison_like_model() -> LinearGaussianModel:
    """A 7-state full-noise-model filter like the fusion's comparison output: each gyro's bias
    instability a Gauss-Markov state (correlation times 5.4-43 s at 100 Hz), whose gain modes after a
    gap change too fast for a quartic over 128 steps but not over 32."""
    rrw, arw, omega_var = _noise()
    states = [
        GaussMarkovState(f"gyro{i + 1}", sigma, tc, 10.0, GM_PEAK_X * tc)
        for i, (sigma, tc) in enumerate([(0.0032, 21.6), (0.0024, 5.4), (0.0028, 43.3)])
    ]
    return full_model(rrw, arw, omega_var, PERIOD, states, np.eye(3))


def test_chunks_that_fail_are_cut_in_halves_and_still_within_tolerance_at_every_step():
    """After a gap of 100 rows: the chunks the quartic rejects at their full 128 steps are cut in
    halves (refined_gains) until they pass or reach 2^MIN_LOG2_LENGTH steps; every step of the result
    is within the tolerance of the per-step recursion (plus its own drift, as above), and far fewer
    steps than the rejected chunks hold ran that recursion."""
    model = comparison_like_model()
    engine = FilterEngine(model)
    X = engine.advance(engine.predicted(model.P0), 20_000)
    for _ in range(100):  # missing rows: predictions only
        X = model.F @ X @ model.F.T + model.state_noise
    log2_length = 7
    starts = engine.chunk_starts(X, log2_length, 32)
    half = engine.doubling_map(log2_length - 1).apply(starts)
    _, smooth = interpolated_gains(engine, starts, half, log2_length)
    gains, riccati, _ = refined_gains(engine, starts, half, log2_length)
    exact, _ = engine.riccati_pass(starts, 1 << log2_length)
    rejected = int((~smooth).sum()) << log2_length
    assert 0 < 10 * riccati < rejected  # measured 120 of 2560
    error = np.abs(gains - exact).max(axis=(2, 3)) / np.abs(exact).max(axis=(0, 2, 3))  # (L, C)
    drift = error[:: 1 << (MIN_LOG2_LENGTH - 2)].max(axis=0)  # at every node of the shortest chunks
    assert drift.max() < 2 * INTERPOLATION_TOLERANCE  # the recursion's own rounding (measured 1.0e-11)
    assert np.all(error.max(axis=0) <= INTERPOLATION_TOLERANCE + 2 * drift)  # measured 1.06e-11 at most
