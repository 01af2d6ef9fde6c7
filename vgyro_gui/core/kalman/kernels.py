"""The Kalman engines' per-step loops, compiled with numba: the state recursions as one plain loop over the
samples instead of numpy calls chunked across them, and the Riccati maps' images and compositions on stacks
of small matrices.

The gains of a filter do not depend on the data, so once :mod:`~vgyro_gui.core.kalman.fast` and
:mod:`~vgyro_gui.core.kalman.gaps` have them, the states are a linear recursion over the samples. In numpy
that recursion needed a two-level chunked form (each chunk's transition and zero-start response, then
the chunk starts chained, then the recursion again from them), about 8 numpy calls per step of a chunk,
and was half of ``fuse``'s CPU time on an 8 h record. Here it is the textbook loop, ~70 multiply-adds a
step for 6 states and 3 gyros, and it runs without the GIL (``nogil``), so the fusion's threads filter
side by side on both cores.

The kernels (units: those of the model's states and measurements, e.g. deg/s, and their squares for
covariances; no unit is assumed):

- :func:`filter_states`: ``x_k = F x_{k-1} + K_k (z_k - H F x_{k-1})`` with a gain per step, for r records
  filtered with the same gains (a record and its twin);
- :func:`steady_states`: the same with one constant gain, as ``x_k = A x_{k-1} + K z_k``;
- :func:`linear_recursion`: ``x_k = A_k x_{k-1} + u_k`` (the RTS smoother's backward pass);
- :func:`riccati_apply`: ``W + A X (I + G X)^-1 A^T`` of a stack of covariances (``RiccatiMap.apply``,
  under every chunk start, interpolation node and gap: 1.6-2x numpy's batched solve and products);
- :func:`riccati_then`: two maps composed (``RiccatiMap.then``: the doubling maps, and the gap engine's
  map of each run and gap, 2-2.3x numpy);
- :func:`scatter_gains`: the gap engine's chunk gains put at the rows of their runs (a Python loop of
  one slice copy per run before);
- :func:`arma_innovations`: an ARMA model's Kalman filter for its exact likelihood (the ARMA fit's
  maximum likelihood, :mod:`vgyro_gui.core.fusion.arma_likelihood`; statsmodels' filter held the GIL).

Each equals the numpy code it replaces to rounding (tests/core/test_kalman_kernels.py against plain
numpy loops of the same equations; the engines against filterpy in the other Kalman tests).

Cost of compiling: nothing is compiled, and numba is not imported, until the first kernel is called
(``vgyro --help`` and the GUI's start import this module, not numba). Each kernel is compiled once per
process, for one signature (arrays of any layout, inputs read-only), and cached on disk (``cache=True``:
in ``__pycache__`` beside this file, or numba's user-wide cache directory where that is not writable or
the program is frozen). Measured on this machine (2 cores, load 4-7, CPU seconds; scipy already
imported, as it is wherever vgyro filters): ``import numba`` 0.2-0.3 s; the first kernel of a process
0.23-0.45 s from the cache (numba's own set-up), each further one 0.01 s; compiled from nothing (a fresh
install, or this file changed) 4-5.5 s for the first, 0.4-1 s each further one. Loading holds the GIL,
so warming the kernels in a background thread would stall a GUI thread for as long: the first filter
loads them instead.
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


def riccati_apply(A: np.ndarray, G: np.ndarray, W: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``W + A X (I + G X)^-1 A^T``, symmetrised, for predicted covariances X (n, n) or a stack of them,
    and maps (A, G, W) of one or as many (the image of :class:`~vgyro_gui.core.kalman.fast.RiccatiMap`).

    ``I + G X`` is solved by Gaussian elimination with partial pivoting, as LAPACK's ``gesv`` (it is never
    singular: G and X are positive semi-definite, so the eigenvalues of G X are >= 0). Units: those of X.
    """
    shape = np.broadcast_shapes(A.shape, G.shape, W.shape, X.shape)
    n = shape[-1]
    stacks = [np.broadcast_to(M, shape).reshape(-1, n, n) for M in (A, G, W, X)]
    out = np.empty(stacks[-1].shape)
    _kernel("riccati_apply")(*stacks, out)
    return out.reshape(shape)


def riccati_then(
    first: tuple[np.ndarray, np.ndarray, np.ndarray], later: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, G, W) of the map that applies the map ``first`` = (A1, G1, W1), then ``later`` = (A2, G2, W2)
    (each matrix (n, n) or a stack of them, composed pairwise; :meth:`RiccatiMap.then
    <vgyro_gui.core.kalman.fast.RiccatiMap.then>`)::

        A = A2 (I + W1 G2)^-1 A1,   W = W2 + A2 (I + W1 G2)^-1 W1 A2^T,   G = G1 + A1^T (I + G2 W1)^-1 G2 A1

    with G and W symmetrised (both solves by Gaussian elimination with partial pivoting; neither matrix is
    singular, the G and W being positive semi-definite)."""
    shape = np.broadcast_shapes(*(M.shape for M in (*first, *later)))
    n = shape[-1]
    stacks = [np.broadcast_to(M, shape).reshape(-1, n, n) for M in (*first, *later)]
    out = np.empty((stacks[0].shape[0], 3, n, n))
    _kernel("riccati_then")(*stacks, out)
    return out[:, 0].reshape(shape), out[:, 1].reshape(shape), out[:, 2].reshape(shape)


def scatter_gains(gains: np.ndarray, first: np.ndarray, steps: np.ndarray, chunk_gains: np.ndarray) -> None:
    """Put the first ``steps[c]`` gains of each chunk c of ``chunk_gains`` (L, C, n, m, step-major) at rows
    ``first[c]`` on of ``gains`` (N, n, m), in place (the gap engine's runs between gaps)."""
    first, steps = np.asarray(first, dtype=np.int64), np.asarray(steps, dtype=np.int64)
    fits = first.shape == steps.shape and steps.size <= chunk_gains.shape[1]
    if steps.size and fits:
        fits = steps.max() <= chunk_gains.shape[0] and (first + steps).max() <= len(gains)
    if not fits:
        raise ValueError(f"{steps.size} chunks of {chunk_gains.shape[:2]} gains do not fit {len(gains)} rows")
    _kernel("scatter_gains")(first, steps, chunk_gains, gains)


def arma_innovations(
    phi: np.ndarray, R: np.ndarray, P0: np.ndarray, y: np.ndarray
) -> tuple[float, float, int]:
    """The Kalman filter of an ARMA model in state-space form over ``y`` (N,) (NaN: missing, predicted
    over): ``(sum of v_t^2 / F_t, sum of log F_t, samples measured)``, v_t the innovations and F_t their
    variances for a unit innovation variance (the likelihood with sigma2 concentrated out:
    :mod:`vgyro_gui.core.fusion.arma_likelihood`).

    The state (r,) is Harvey's: transition ``T[i, 0] = phi[i]``, ``T[i, i + 1] = 1``; measured ``x_t =
    state[0]``; noise loading ``R`` (r,) = (1, r1, ..., r_{r-1}); ``phi`` and ``R`` zero-padded to r;
    ``P0`` (r, r) the stationary covariance of the state before the first sample (its mean is 0)."""
    out = np.empty(3)
    _kernel("arma_innovations")(phi, R, P0, y, out)
    return float(out[0]), float(out[1]), int(out[2])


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


def _solve_in_place(M, B):
    """``B <- M^-1 B`` for M (n, n) and B (n, k) by Gaussian elimination with partial pivoting (LAPACK's
    ``gesv``); M is overwritten. Compiled for the kernels that call it (:func:`_compiled`)."""
    n, k = B.shape
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(M[row, col]) > abs(M[pivot, col]):
                pivot = row
        if pivot != col:
            for j in range(n):
                M[col, j], M[pivot, j] = M[pivot, j], M[col, j]
            for j in range(k):
                B[col, j], B[pivot, j] = B[pivot, j], B[col, j]
        for row in range(col + 1, n):
            factor = M[row, col] / M[col, col]
            for j in range(col + 1, n):
                M[row, j] -= factor * M[col, j]
            for j in range(k):
                B[row, j] -= factor * B[col, j]
    for col in range(n - 1, -1, -1):
        for j in range(k):
            total = B[col, j]
            for i in range(col + 1, n):
                total -= M[col, i] * B[i, j]
            B[col, j] = total / M[col, col]


def _riccati_then(A1, G1, W1, A2, G2, W2, out):
    """The loop of :func:`riccati_then` into ``out`` (C, 3, n, n): A, G, W of each composed map."""
    count, n = A1.shape[:2]
    M, inner, S, T = np.empty((n, n)), np.empty((n, 2 * n)), np.empty((n, n)), np.empty((n, n))
    for c in range(count):
        for i in range(n):  # inner = (I + W1 G2)^-1 [A1 | W1], S = (I + G2 W1)^-1 G2
            for j in range(n):
                total = 1.0 if i == j else 0.0
                for k in range(n):
                    total += W1[c, i, k] * G2[c, k, j]
                M[i, j] = total
                inner[i, j] = A1[c, i, j]
                inner[i, n + j] = W1[c, i, j]
                S[i, j] = G2[c, i, j]
        for i in range(n):
            for j in range(n):
                T[i, j] = M[j, i]  # I + G2 W1 = (I + W1 G2)^T: W1 and G2 are symmetric
        _solve_in_place(M, inner)
        _solve_in_place(T, S)
        for i in range(n):
            for j in range(n):
                a = left = right = 0.0
                for k in range(n):
                    a += A2[c, i, k] * inner[k, j]
                    left += A2[c, i, k] * inner[k, n + j]
                    right += A1[c, k, i] * S[k, j]
                out[c, 0, i, j] = a
                M[i, j] = left  # A2 (I + W1 G2)^-1 W1
                T[i, j] = right  # A1^T (I + G2 W1)^-1 G2
        for i in range(n):
            for j in range(n):
                w, g = W2[c, i, j], G1[c, i, j]
                for k in range(n):
                    w += M[i, k] * A2[c, j, k]
                    g += T[i, k] * A1[c, k, j]
                out[c, 1, i, j] = g
                out[c, 2, i, j] = w
        for part in (1, 2):
            for i in range(n):
                for j in range(i):
                    mean = 0.5 * (out[c, part, i, j] + out[c, part, j, i])
                    out[c, part, i, j] = out[c, part, j, i] = mean


def _riccati_apply(A, G, W, X, out):
    """The loop of :func:`riccati_apply` into ``out``, matrix by matrix."""
    count, n = X.shape[:2]
    M, right, AX = np.empty((n, n)), np.empty((n, n)), np.empty((n, n))
    for c in range(count):
        for i in range(n):
            for j in range(n):
                total = 1.0 if i == j else 0.0
                product = 0.0
                for k in range(n):
                    total += G[c, i, k] * X[c, k, j]
                    product += A[c, i, k] * X[c, k, j]
                M[i, j] = total
                AX[i, j] = product
                right[i, j] = A[c, j, i]
        _solve_in_place(M, right)  # M^-1 A^T
        for i in range(n):
            for j in range(n):
                total = W[c, i, j]
                for k in range(n):
                    total += AX[i, k] * right[k, j]
                out[c, i, j] = total
        for i in range(n):
            for j in range(i):
                mean = 0.5 * (out[c, i, j] + out[c, j, i])
                out[c, i, j] = out[c, j, i] = mean


def _scatter_gains(first, steps, chunk_gains, gains):
    """The loop of :func:`scatter_gains`."""
    n, m = gains.shape[1:]
    for c in range(first.size):
        for s in range(steps[c]):
            for i in range(n):
                for a in range(m):
                    gains[first[c] + s, i, a] = chunk_gains[s, c, i, a]


#: the plain functions and their arguments' types (f: float64, i: int64; the number of dimensions):
#: read-only inputs, then the array they fill
def _arma_innovations(phi, R, P0, y, out):
    """The loop of :func:`arma_innovations` into ``out`` (3,)."""
    r = P0.shape[0]
    state, column = np.zeros(r), np.empty(r)
    P, TP = P0.copy(), np.empty((r, r))
    squares = logs = 0.0
    measured = 0
    for t in range(y.shape[0]):
        value = y[t]
        if value == value:  # measured: the update
            F = P[0, 0]
            v = value - state[0]
            squares += v * v / F
            logs += np.log(F)
            measured += 1
            for i in range(r):
                column[i] = P[i, 0]
            for i in range(r):
                state[i] += column[i] * v / F
                for j in range(r):
                    P[i, j] -= column[i] * column[j] / F
        first = state[0]  # the prediction: state = T state, P = T P T' + R R'
        for i in range(r):
            state[i] = phi[i] * first + (state[i + 1] if i + 1 < r else 0.0)
        for i in range(r):
            for j in range(r):
                TP[i, j] = phi[i] * P[0, j] + (P[i + 1, j] if i + 1 < r else 0.0)
        for i in range(r):
            for j in range(r):
                P[i, j] = TP[i, 0] * phi[j] + (TP[i, j + 1] if j + 1 < r else 0.0) + R[i] * R[j]
    out[0], out[1], out[2] = squares, logs, measured


_KERNELS: dict[str, tuple[Callable[..., None], str]] = {
    "filter_states": (_filter_states, "f2 f2 f4 f3 f2 f3"),
    "steady_states": (_steady_states, "f2 f2 f3 f2 f3"),
    "linear_recursion": (_linear_recursion, "f3 f2 f1 f2"),
    "riccati_apply": (_riccati_apply, "f3 f3 f3 f3 f3"),
    "riccati_then": (_riccati_then, "f3 f3 f3 f3 f3 f3 f4"),
    "scatter_gains": (_scatter_gains, "i1 i1 f4 f3"),
    "arma_innovations": (_arma_innovations, "f1 f1 f2 f1 f1"),
}


def load_all() -> None:
    """Compile, or load from numba's cache, every kernel now: what the first filter of a process would
    pay (0.3-0.7 s from the cache, ~10 s compiled from nothing), for :mod:`vgyro_gui.core.preload`."""
    for name in _KERNELS:
        _kernel(name)


def _kernel(name: str) -> Callable[..., None]:
    """The compiled kernel ``name``, compiled (or loaded from numba's cache) on its first use in the
    process, under a lock so that threads filtering at once pay it once."""
    with _LOCK:
        if name not in _COMPILED:
            _COMPILED[name] = _compiled(*_KERNELS[name])
        return _COMPILED[name]


def _compiled(function: Callable[..., None], arguments: str) -> Any:
    """``function`` compiled by numba for arrays of any layout of the given ``arguments`` (types), all
    but the last read-only (so the model's frozen matrices and reversed views pass as they are)."""
    import numba  # here, not at the top: only code that filters pays its import

    def array(spec: str, readonly: bool) -> Any:
        dtype = numba.float64 if spec[0] == "f" else numba.int64
        return numba.types.Array(dtype, int(spec[1:]), "A", readonly=readonly)

    module = globals()
    if not isinstance(module["_solve_in_place"], numba.core.dispatcher.Dispatcher):
        # the kernels' shared solver: compiled first, so that the kernels calling it find it compiled
        module["_solve_in_place"] = numba.njit(cache=True, nogil=True)(_solve_in_place)
    *inputs, output = arguments.split()
    signature = numba.void(*(array(spec, True) for spec in inputs), array(output, False))
    return numba.njit(signature, cache=True, nogil=True)(function)
