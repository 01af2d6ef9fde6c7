"""The Kalman engines' per-step state recursions, compiled with numba: one plain loop over the samples
instead of numpy calls chunked across them.

The gains of a filter do not depend on the data, so once :mod:`~vgyro_gui.core.kalman.fast` and
:mod:`~vgyro_gui.core.kalman.gaps` have them, the states are a linear recursion over the samples. In numpy
that recursion needed a two-level chunked form (each chunk's transition and zero-start response, then
the chunk starts chained, then the recursion again from them), about 8 numpy calls per step of a chunk,
and was half of ``fuse``'s CPU time on an 8 h record. Here it is the textbook loop, ~70 multiply-adds a
step for 6 states and 3 gyros, and it runs without the GIL (``nogil``), so the fusion's threads filter
side by side on both cores.

The kernels (units: those of the model's states and measurements, e.g. deg/s; no unit is assumed):

- :func:`filter_states`: ``x_k = F x_{k-1} + K_k (z_k - H F x_{k-1})`` with a gain per step, for r records
  filtered with the same gains (a record and its twin);
- :func:`steady_states`: the same with one constant gain, as ``x_k = A x_{k-1} + K z_k``;
- :func:`linear_recursion`: ``x_k = A_k x_{k-1} + u_k`` (the RTS smoother's backward pass).

The filtered states equal the chunked numpy recursion they replace to rounding (tested:
tests/core/test_kalman_kernels.py against a plain numpy loop, and the engines against filterpy).

Cost of compiling: nothing is compiled, and numba is not imported, until the first kernel is called
(``vgyro --help`` and the GUI's start import this module, not numba). Each kernel is compiled once per
process, for one signature (float64 arrays of any layout, inputs read-only), and cached on disk
(``cache=True``: in ``__pycache__`` beside this file, or numba's user-wide cache directory where that is
not writable). Measured on this machine (2 cores, load ~1): ``import numba`` 0.25-0.4 s; each kernel's
first call 0.05-0.1 s from the cache, 0.5-0.9 s compiled from nothing. Both hold the GIL, so warming the
kernels in a background thread would stall a GUI thread for as long: they are loaded by the first
filter instead.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np

_LOCK = threading.Lock()
_COMPILED: dict[str, Callable[..., None]] = {}


def filter_states(
    F: np.ndarray, H: np.ndarray, gains: np.ndarray, z: np.ndarray, x_start: np.ndarray
) -> np.ndarray:
    """States (N, r, n) of x_k = F x_{k-1} + K_k (z_k - H F x_{k-1}), k = 0 .. N-1, from ``x_start`` (r, n).

    Parameters
    ----------
    F : (n, n) ndarray
        State transition.
    H : (m, n) ndarray
        Measurement matrix.
    gains : (C, L, n, m) ndarray
        The gain of step k is ``gains[k // L, k % L]`` (C L >= N; any strides: the batch engine passes
        its step-major (L, C) stack swapped, a view).
    z : (N, r, m) ndarray
        r records of samples, filtered with the same gains (no NaN: a cell not measured enters as 0
        with a zero gain column).
    x_start : (r, n) ndarray
        The filtered states before the first sample.
    """
    steps, records = z.shape[:2]
    if gains.shape[0] * gains.shape[1] < steps or gains.shape[2:] != (F.shape[0], H.shape[0]):
        raise ValueError(f"gains of shape {gains.shape} for {steps} steps of F {F.shape}, H {H.shape}")
    out = np.empty((steps, records, F.shape[0]))
    _kernel("filter_states")(F, H, gains, z, _floats(x_start, (records, F.shape[0])), out)
    return out


def steady_states(A: np.ndarray, K: np.ndarray, z: np.ndarray, x_start: np.ndarray) -> np.ndarray:
    """States (N, r, n) of x_k = A x_{k-1} + K z_k from ``x_start`` (r, n), for r records z (N, r, m): the
    filter with the constant gain K (n, m), ``A = F - K H F``."""
    steps, records = z.shape[:2]
    if K.shape != (A.shape[0], z.shape[2]):
        raise ValueError(f"a gain of shape {K.shape} for A {A.shape} and samples {z.shape}")
    out = np.empty((steps, records, A.shape[0]))
    _kernel("steady_states")(A, K, z, _floats(x_start, (records, A.shape[0])), out)
    return out


def linear_recursion(A: np.ndarray, u: np.ndarray, x_start: np.ndarray) -> np.ndarray:
    """States (N, n) of x_k = A_k x_{k-1} + u_k, k = 0 .. N-1, from ``x_start`` (n,), for A (N, n, n) and
    u (N, n) (any strides, e.g. reversed views)."""
    if A.shape[:1] != u.shape[:1] or A.shape[1:] != (u.shape[1], u.shape[1]):
        raise ValueError(f"matrices of shape {A.shape} for inputs of shape {u.shape}")
    out = np.empty(u.shape)
    _kernel("linear_recursion")(A, u, _floats(x_start, u.shape[1:]), out)
    return out


def _floats(x: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``x`` as float64 of ``shape`` (a view where it already is one)."""
    return np.asarray(x, dtype=float).reshape(shape)


def _filter_states(F, H, gains, z, x_start, out):
    """The loop of :func:`filter_states` into ``out``: record by record, each record's state in a vector
    of its own (measured: 1.2-1.4x the loop with the records inside the steps)."""
    steps, records, m = z.shape
    n = F.shape[0]
    length = gains.shape[1]
    state, predicted = np.empty(n), np.empty(n)
    for r in range(records):
        state[:] = x_start[r]
        chunk = step = 0
        for k in range(steps):
            for i in range(n):
                total = 0.0
                for j in range(n):
                    total += F[i, j] * state[j]
                predicted[i] = total
            state[:] = predicted
            for a in range(m):
                innovation = z[k, r, a]
                for j in range(n):
                    innovation -= H[a, j] * predicted[j]
                for i in range(n):
                    state[i] += gains[chunk, step, i, a] * innovation
            out[k, r] = state
            step += 1
            if step == length:
                chunk, step = chunk + 1, 0


def _steady_states(A, K, z, x_start, out):
    """The loop of :func:`steady_states` into ``out``, record by record."""
    steps, records, m = z.shape
    n = A.shape[0]
    state = np.empty(n)
    for r in range(records):
        state[:] = x_start[r]
        for k in range(steps):
            for i in range(n):
                total = 0.0
                for j in range(n):
                    total += A[i, j] * state[j]
                for a in range(m):
                    total += K[i, a] * z[k, r, a]
                out[k, r, i] = total
            state[:] = out[k, r]


def _linear_recursion(A, u, x_start, out):
    """The loop of :func:`linear_recursion` into ``out``."""
    steps, n = u.shape
    state = x_start.copy()
    for k in range(steps):
        for i in range(n):
            total = u[k, i]
            for j in range(n):
                total += A[k, i, j] * state[j]
            out[k, i] = total
        state[:] = out[k]


#: the plain functions and the dimensions of their arguments: read-only inputs, then the array they fill
_KERNELS: dict[str, tuple[Callable[..., None], tuple[int, ...]]] = {
    "filter_states": (_filter_states, (2, 2, 4, 3, 2, 3)),
    "steady_states": (_steady_states, (2, 2, 3, 2, 3)),
    "linear_recursion": (_linear_recursion, (3, 2, 1, 2)),
}


def _kernel(name: str) -> Callable[..., None]:
    """The compiled kernel ``name``, compiled (or loaded from numba's cache) on its first use in the
    process, under a lock so that threads filtering at once pay it once."""
    with _LOCK:
        if name not in _COMPILED:
            _COMPILED[name] = _compiled(*_KERNELS[name])
        return _COMPILED[name]


def _compiled(function: Callable[..., None], dimensions: tuple[int, ...]) -> Any:
    """``function`` compiled by numba for float64 arrays of any layout with the given dimensions, all but
    the last read-only (so the model's frozen matrices and reversed views pass as they are)."""
    import numba  # here, not at the top: only code that filters pays its import

    def array(ndim: int, readonly: bool) -> Any:
        return numba.types.Array(numba.float64, ndim, "A", readonly=readonly)

    *inputs, output = dimensions
    signature = numba.void(*(array(d, True) for d in inputs), array(output, False))
    return numba.njit(signature, cache=True, nogil=True)(function)
