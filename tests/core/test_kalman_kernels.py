"""The compiled state recursions (core.kalman.kernels) against plain numpy loops of the same equations,
on the layouts the engines pass (strided and reversed views, read-only model matrices, twin records);
and numba is imported by the first filter, not by importing the package."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from vgyro_gui.core.kalman import kernels


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _problem(steps: int = 300, records: int = 2, n: int = 6, m: int = 3, seed: int = 0):
    rng = np.random.default_rng(seed)
    F = _frozen(np.eye(n) + 0.05 * rng.standard_normal((n, n)))
    H = _frozen(rng.standard_normal((m, n)))
    gains = 0.1 * rng.standard_normal((steps, n, m))
    z = rng.standard_normal((steps, records, m))
    x_start = rng.standard_normal((records, n))
    return F, H, gains, z, x_start


def _reference_filter(F, H, gains, z, x_start):
    x = x_start.copy()
    out = np.empty((z.shape[0], *x.shape))
    for k in range(z.shape[0]):
        predicted = x @ F.T
        x = predicted + (z[k] - predicted @ H.T) @ gains[k].T
        out[k] = x
    return out


def test_filter_states_equal_the_loop_of_the_equations_in_the_engines_step_major_layout():
    F, H, gains, z, x_start = _problem()
    length = 64  # the batch engine's stack is (L, C, n, m), step c L + i at [i, c]; padded past N
    chunks = -(-z.shape[0] // length)
    padded = np.zeros((chunks * length, *gains.shape[1:]))
    padded[: z.shape[0]] = gains
    step_major = np.ascontiguousarray(padded.reshape(chunks, length, *gains.shape[1:]).swapaxes(0, 1))
    states = kernels.filter_states(F, H, step_major.swapaxes(0, 1), z, x_start)
    reference = _reference_filter(F, H, gains, z, x_start)
    assert states.shape == reference.shape
    np.testing.assert_allclose(states, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    # row-order gains (the gap engine's), one record alone: the same states
    alone = kernels.filter_states(F, H, gains[None], z[:, :1], x_start[:1])
    np.testing.assert_allclose(alone, reference[:, :1], rtol=0, atol=1e-12 * np.abs(reference).max())


def test_steady_states_equal_the_constant_gain_loop():
    F, H, gains, z, x_start = _problem(seed=1)
    K = gains[0]
    A = F - K @ H @ F
    reference = _reference_filter(F, H, np.broadcast_to(K, gains.shape), z, x_start)
    states = kernels.steady_states(A, K, z, x_start)
    np.testing.assert_allclose(states, reference, rtol=0, atol=1e-12 * np.abs(reference).max())


def test_linear_recursion_runs_on_reversed_views():
    rng = np.random.default_rng(2)
    A = 0.3 * rng.standard_normal((200, 5, 5))
    u = rng.standard_normal((200, 5))
    x = rng.standard_normal(5)
    reference = np.empty_like(u)
    state = x.copy()
    for k, (a, b) in enumerate(zip(A[::-1], u[::-1])):
        state = reference[k] = a @ state + b
    states = kernels.linear_recursion(A[::-1], u[::-1], x)
    np.testing.assert_allclose(states, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    assert kernels.linear_recursion(A[:0], u[:0], x).shape == (0, 5)


def _psd(rng, count: int, n: int) -> np.ndarray:
    B = rng.standard_normal((count, n, n))
    return B @ np.swapaxes(B, 1, 2)


def test_riccati_apply_equals_the_map_in_numpy_for_stacks_and_single_maps():
    rng = np.random.default_rng(3)
    A, G, W, X = rng.standard_normal((5, 7, 7)), _psd(rng, 5, 7), _psd(rng, 5, 7), _psd(rng, 5, 7)
    right = np.linalg.solve(np.eye(7) + G @ X, np.swapaxes(A, 1, 2))
    expected = W + A @ X @ right
    expected = 0.5 * (expected + np.swapaxes(expected, 1, 2))
    image = kernels.riccati_apply(A, G, W, X)
    np.testing.assert_allclose(image, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    assert np.array_equal(image, np.swapaxes(image, 1, 2))
    one = kernels.riccati_apply(_frozen(A[0]), G[0], W[0], X)  # one map applied to a stack
    np.testing.assert_allclose(one[2], kernels.riccati_apply(A[0], G[0], W[0], X[2]), rtol=1e-14)
    assert one.shape == X.shape and kernels.riccati_apply(A[0], G[0], W[0], X[2]).shape == (7, 7)


def test_riccati_then_composes_maps_as_applying_one_after_the_other():
    rng = np.random.default_rng(5)
    first = (rng.standard_normal((4, 6, 6)), _psd(rng, 4, 6), _psd(rng, 4, 6))
    later = (0.5 * rng.standard_normal((6, 6)), _psd(rng, 1, 6)[0], _psd(rng, 1, 6)[0])  # one map for all
    A, G, W = kernels.riccati_then(first, later)
    assert A.shape == G.shape == W.shape == (4, 6, 6)
    X = _psd(rng, 4, 6)
    stepped = kernels.riccati_apply(*later, kernels.riccati_apply(*first, X))
    composed = kernels.riccati_apply(A, G, W, X)
    np.testing.assert_allclose(composed, stepped, rtol=0, atol=1e-11 * np.abs(stepped).max())
    # the formula itself, in numpy (the code this kernel replaced)
    inner = np.linalg.solve(np.eye(6) + first[2] @ later[1], np.concatenate(first[::2], axis=-1))
    np.testing.assert_allclose(A, later[0] @ inner[..., :6], rtol=0, atol=1e-12 * np.abs(A).max())
    assert np.array_equal(G, np.swapaxes(G, 1, 2)) and np.array_equal(W, np.swapaxes(W, 1, 2))


def test_scatter_gains_puts_each_chunks_first_steps_at_its_rows():
    rng = np.random.default_rng(4)
    chunk_gains = rng.standard_normal((8, 3, 2, 1))
    gains = np.zeros((30, 2, 1))
    kernels.scatter_gains(gains, np.array([0, 10, 25]), np.array([8, 3, 5]), chunk_gains)
    expected = np.zeros_like(gains)
    for row, count, c in ((0, 8, 0), (10, 3, 1), (25, 5, 2)):
        expected[row : row + count] = chunk_gains[:count, c]
    assert np.array_equal(gains, expected)
    with pytest.raises(ValueError, match="do not fit"):
        kernels.scatter_gains(gains, np.array([28]), np.array([5]), chunk_gains)


def test_inconsistent_shapes_are_refused_before_the_compiled_loop():
    F, H, gains, z, x_start = _problem(steps=10)
    with pytest.raises(ValueError, match="gains of shape"):
        kernels.filter_states(F, H, gains[None, :5], z, x_start)
    with pytest.raises(ValueError, match="a gain of shape"):
        kernels.steady_states(F, gains[0, :, :2], z, x_start)
    with pytest.raises(ValueError, match="matrices of shape"):
        kernels.linear_recursion(np.zeros((9, 6, 6)), np.zeros((10, 6)), np.zeros(6))


def test_numba_is_imported_by_the_first_filter_not_by_the_package():
    probe = (
        "import sys, numpy as np; import vgyro_gui.core.kalman as k; import vgyro_gui.core.fusion.pipeline;"
        "print('numba' in sys.modules);"
        "k.run_filter(k.LinearGaussianModel(np.eye(1), np.eye(1), np.eye(1), np.eye(1), np.eye(1),"
        " np.zeros(1), np.eye(1)), np.zeros((5, 1)));"
        "print('numba' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "True"]
