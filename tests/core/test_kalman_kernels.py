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
