"""Products and solves on stacks of small matrices, shaped for numpy's fast paths (the batch Kalman
engine's kernels, :mod:`vgyro_gui.core.kalman.fast`)."""

from __future__ import annotations

import numpy as np


def symmetric(P: np.ndarray) -> np.ndarray:
    """The symmetric part of a matrix or of each matrix in a stack."""
    return 0.5 * (P + np.swapaxes(P, -1, -2))


def transposed(M: np.ndarray) -> np.ndarray:
    """The transpose of a matrix or of each matrix in a stack, as a C-contiguous copy (numpy's matmul
    takes a slow path for transposed views: 3-20x slower on these small stacks)."""
    return np.ascontiguousarray(np.swapaxes(M, -1, -2))


def times(stack: np.ndarray, M: np.ndarray) -> np.ndarray:
    """``stack @ M`` for an array (..., b) and a matrix M (b, c).

    As 2-D products of at most 2^18 / (b c) rows each, which OpenBLAS runs single-threaded: 3-6x
    faster than numpy's loop over the rows as small matrices (measured on (65,536, 7) @ (7, 3)), and
    no larger 2-D product, as those go multi-threaded and stall 15-40x on a loaded machine.
    """
    rows = stack.size // stack.shape[-1]
    flat = stack.reshape(rows, stack.shape[-1])
    step = max(1, (1 << 18) // M.size)
    if rows <= step:
        return (flat @ M).reshape(*stack.shape[:-1], M.shape[1])
    out = np.empty((rows, M.shape[1]))
    for start in range(0, rows, step):
        np.matmul(flat[start : start + step], M, out=out[start : start + step])
    return out.reshape(*stack.shape[:-1], M.shape[1])


def solve_spd(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``S^-1 B`` for a stack of small symmetric positive definite S (C, m, m) and B (C, m, k).

    Gauss-Jordan elimination (no pivoting needed for SPD matrices) on the stack laid out as (m, m + k, C),
    so that each row operation is one elementwise numpy call on contiguous rows of C values: 3-4x faster
    than one LAPACK call per matrix for m = 3.
    """
    m = S.shape[-1]
    work = np.empty((m, m + B.shape[-1], S.shape[0]))
    work[:, :m] = S.transpose(1, 2, 0)
    work[:, m:] = B.transpose(1, 2, 0)
    for j in range(m):
        pivot_row = work[j] / work[j, j]
        work -= work[:, j, None] * pivot_row  # clears row j too; it is put back next
        work[j] = pivot_row
    return np.ascontiguousarray(work[:, m:].transpose(2, 0, 1))
