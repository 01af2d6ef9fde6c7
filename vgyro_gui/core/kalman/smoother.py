"""The Rauch-Tung-Striebel smoother: every state estimated from the whole record, past and future.

Forward, the Kalman filter of :mod:`vgyro_gui.core.kalman.filter` (blocks of
:data:`~vgyro_gui.core.kalman.filter.SEGMENT` samples, NaN = not measured, as there); backward, for
k = N-2 .. 0::

    C_k = P_k F^T (F P_k F^T + G Q G^T)^-1,     x^s_k = x_k + C_k (x^s_{k+1} - F x_k),

with P_k and x_k the filtered covariance and state (filterpy's ``rts_smoother`` in the same step
convention; tests/core/test_kalman.py compares the two). The model is time-invariant, so C_k depends on
P_k alone. The backward pass works block by block from the end: it recomputes the filtered covariances
of one block from the covariance at its start (kept by the forward pass), so memory holds one block of
covariances, and the filtered states of the record (in a temporary file when they exceed
:data:`IN_MEMORY_BYTES`). Each block's backward recursion is one compiled loop
(:func:`~vgyro_gui.core.kalman.kernels.linear_recursion`).
"""

from __future__ import annotations

import tempfile

import numpy as np

from vgyro_gui.core.kalman.fast import FilterEngine
from vgyro_gui.core.kalman.filter import (
    SEGMENT,
    LinearGaussianModel,
    StreamingFilter,
    _as_samples,
    _exact_step,
    _runs,
)
from vgyro_gui.core.kalman.kernels import linear_recursion
from vgyro_gui.core.progress import ProgressCallback, report

#: filtered states larger than this go to a temporary file during smoothing
IN_MEMORY_BYTES = 64 << 20


def _block_covariances(
    engine: FilterEngine, model: LinearGaussianModel, P_start: np.ndarray, z: np.ndarray
) -> np.ndarray:
    """Filtered covariances (k, n, n) over the block ``z`` from the filtered ``P_start``."""
    out = np.empty((z.shape[0], model.n_states, model.n_states))
    P = P_start
    dummy = np.zeros(model.n_states)
    for start, stop, whole in _runs(~np.isnan(z).any(axis=1)):
        if whole:
            out[start:stop] = engine.covariances(P, stop - start)
        else:
            for i in range(start, stop):
                P = out[i] = _exact_step(model, dummy, P, z[i])[1]
        P = out[stop - 1]
    return out


def rts_smooth(
    model: LinearGaussianModel,
    Z: np.ndarray,
    states: slice | list[int] | None = None,
    progress: ProgressCallback | None = None,
) -> np.ndarray:
    """The RTS-smoothed states of ``model`` over ``Z`` (N, m; NaN = not measured).

    Parameters
    ----------
    model : LinearGaussianModel
        The model, with its initial state.
    Z : (N, m) array_like
        The measurements.
    states : slice or list of int, optional
        The states to return (default all); e.g. ``[-1]`` for omega alone.
    progress : callable, optional
        Called with the fraction done (forward then backward); raise ``Cancelled`` to stop.

    Returns
    -------
    ndarray (N, k)
        The smoothed states asked for.
    """
    samples = _as_samples(model, Z)
    total, n = samples.shape[0], model.n_states
    keep = slice(None) if states is None else states
    width = np.empty(n)[keep].size
    if total == 0:
        return np.empty((0, width))
    blocks = [(a, min(total, a + SEGMENT)) for a in range(0, total, SEGMENT)]
    with tempfile.TemporaryFile() as spill:
        if total * n * 8 > IN_MEMORY_BYTES:
            filtered: np.ndarray = np.memmap(spill, dtype=float, mode="w+", shape=(total, n))
        else:
            filtered = np.empty((total, n))
        stream = StreamingFilter(model)
        starts = []
        report(progress, 0.0)
        for i, (a, b) in enumerate(blocks):
            starts.append(stream.P)
            filtered[a:b] = stream.update(samples[a:b])
            report(progress, 0.5 * (i + 1) / len(blocks))
        engine = FilterEngine(model)
        F, W = model.F, model.state_noise
        out = np.empty((total, width))
        x_next = None
        for i, ((a, b), P_start) in enumerate(zip(blocks[::-1], starts[::-1])):
            x_f = np.asarray(filtered[a:b])
            P = _block_covariances(engine, model, P_start, samples[a:b])
            predicted = F @ P @ F.T + W
            C = np.swapaxes(np.linalg.solve(predicted, F @ P), -1, -2)  # P F^T predicted^-1
            u = x_f - (C @ (F @ x_f[..., None]))[..., 0]
            if x_next is None:  # the last sample: smoothed = filtered
                smoothed_rev = np.vstack([x_f[-1:], linear_recursion(C[-2::-1], u[-2::-1], x_f[-1])])
            else:
                smoothed_rev = linear_recursion(C[::-1], u[::-1], x_next)
            smoothed = smoothed_rev[::-1]
            out[a:b] = smoothed[:, keep]
            x_next = smoothed[0]
            report(progress, 0.5 + 0.5 * (i + 1) / len(blocks))
        del filtered
    return out
