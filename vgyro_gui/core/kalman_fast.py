"""The batch engine behind :func:`vgyro_gui.core.kalman.run_filter`: an exact Kalman filter in
O(sqrt N) numpy calls.

A textbook filter makes ~15 small numpy calls per sample, so 90,000 samples cost seconds of interpreter
overhead. This engine computes the very same recursion (predict with F and G Q G^T, update with the
Joseph form) but reorders the work so that every numpy call processes many time steps at once:

1. The block of N samples is cut into C chunks of L ~ sqrt(N) steps.
2. The predicted covariance at the start of every chunk comes from the L-step Riccati map, obtained by
   repeated squaring in the structure-preserving form ``X -> W + A X (I + G X)^-1 A^T`` (the doubling
   algorithm's composition rule; no Hamiltonian matrix powers, so no exponential growth).
3. The covariance recursion then runs L steps, vectorised across the C chunks, giving the gain K_k of
   every sample. The covariance never depends on the data.
4. The state recursion x_k = (I - K_k H) F x_{k-1} + K_k z_k is linear: one pass (vectorised across
   chunks) gives each chunk's transition matrix and zero-start response, C cheap steps chain the chunk
   start states, and a last pass runs the recursion from the right start states.

Nothing is approximated: every sample gets its own gain, and the results equal the step-by-step filter to
rounding (tests/core/test_kalman.py compares with filterpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vgyro_gui.core.kalman import LinearGaussianModel


@dataclass(frozen=True)
class RiccatiMap:
    """The predicted-covariance map ``X -> W + A X (I + G X)^-1 A^T`` of one or more filter steps.

    One step of the filter is ``A = F``, ``G = H^T R^-1 H``, ``W = G_noise Q G_noise^T``; composing maps gives
    the map of several steps in the same form, with ``G`` and ``W`` symmetric positive semi-definite.
    """

    A: np.ndarray
    G: np.ndarray
    W: np.ndarray

    @classmethod
    def one_step(cls, model: LinearGaussianModel) -> RiccatiMap:
        """The map from the predicted covariance before sample k to the one before sample k + 1."""
        HtRinv = np.linalg.solve(model.R, model.H).T
        return cls(model.F, _sym(HtRinv @ model.H), model.state_noise)

    def then(self, later: RiccatiMap) -> RiccatiMap:
        """The map that applies ``self`` first, then ``later``."""
        eye = np.eye(self.A.shape[0])
        inner = np.linalg.solve(eye + self.W @ later.G, np.hstack([self.A, self.W]))
        A = later.A @ inner[:, : self.A.shape[1]]
        W = later.W + later.A @ inner[:, self.A.shape[1] :] @ later.A.T
        G = self.G + self.A.T @ np.linalg.solve(eye + later.G @ self.W, later.G) @ self.A
        return RiccatiMap(A, _sym(G), _sym(W))

    def power(self, steps: int) -> RiccatiMap:
        """The map of ``steps`` >= 1 applications of ``self``, by repeated squaring."""
        result: RiccatiMap | None = None
        base = self
        while True:
            if steps & 1:
                result = base if result is None else result.then(base)
            steps >>= 1
            if not steps:
                assert result is not None
                return result
            base = base.then(base)

    def apply(self, X: np.ndarray) -> np.ndarray:
        """The image of the predicted covariance ``X`` (n x n)."""
        eye = np.eye(X.shape[0])
        return _sym(self.W + self.A @ X @ np.linalg.solve(eye + self.G @ X, self.A.T))


@dataclass(frozen=True)
class BlockResult:
    """The filter over one block of samples (see :func:`filter_block`)."""

    x: np.ndarray  # (N, n) filtered states
    innovations: np.ndarray  # (N, m)
    P_diag: np.ndarray  # (N, n) filtered variances
    P: np.ndarray  # (n, n) filtered covariance after the last sample


def _sym(P: np.ndarray) -> np.ndarray:
    return 0.5 * (P + np.swapaxes(P, -1, -2))


def _solve_spd(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``S^-1 B`` for a stack of small symmetric positive definite S (C, m, m) and B (C, m, k).

    Gauss-Jordan elimination vectorised across the stack (no pivoting needed for SPD matrices): m
    elementwise steps instead of one LAPACK call per matrix, which dominates for m = 3.
    """
    work = np.concatenate([S, B], axis=-1)
    m = S.shape[-1]
    for j in range(m):
        work[:, j] /= work[:, j, j, None]
        column = work[:, :, j, None].copy()
        column[:, j] = 0.0
        work -= column * work[:, j, None, :]
    return work[:, :, m:]


def _matvec(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    return (M @ v[..., None])[..., 0]


def _chunking(steps: int) -> tuple[int, int]:
    length = max(1, math.isqrt(steps - 1) + 1) if steps > 1 else 1
    return length, -(-steps // length)


def gain_sequence(
    model: LinearGaussianModel, P_start: np.ndarray, steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gains and filtered variances of ``steps`` >= 1 samples from the filtered covariance ``P_start``.

    Returns ``(K, P_diag, P_end)``: K is (C, L, n, m) in chunk order (sample k = c L + i, padded past
    ``steps``), P_diag is (steps, n), P_end (n x n) is the filtered covariance after the last sample.
    """
    F, H, R, W = model.F, model.H, model.R, model.state_noise
    n, m = model.n_states, model.n_obs
    length, chunks = _chunking(steps)
    starts = np.empty((chunks, n, n))
    starts[0] = _sym(F @ P_start @ F.T + W)
    if chunks > 1:
        chunk_map = RiccatiMap.one_step(model).power(length)
        for c in range(1, chunks):
            starts[c] = chunk_map.apply(starts[c - 1])
    gains = np.empty((chunks, length, n, m))
    p_diag = np.empty((chunks, length, n))
    last_chunk, last_step = divmod(steps - 1, length)
    P_end = np.empty((n, n))
    Xp = starts
    eye = np.eye(n)
    for i in range(length):
        HX = H @ Xp  # (C, m, n)
        S = HX @ H.T + R
        K = np.swapaxes(_solve_spd(S, HX), -1, -2)  # (C, n, m)
        A = eye - K @ H
        P = _sym(A @ Xp @ np.swapaxes(A, -1, -2) + K @ R @ np.swapaxes(K, -1, -2))
        gains[:, i] = K
        p_diag[:, i] = np.diagonal(P, axis1=-2, axis2=-1)
        if i == last_step:
            P_end = P[last_chunk].copy()
        Xp = _sym(F @ P @ F.T + W)
    return gains, p_diag.reshape(-1, n)[:steps], P_end


def filter_block(
    model: LinearGaussianModel, x_start: np.ndarray, P_start: np.ndarray, Z: np.ndarray
) -> BlockResult:
    """Filter the samples ``Z`` (N x m, N >= 1) from the filtered ``x_start`` and ``P_start``."""
    F, H = model.F, model.H
    n, m = model.n_states, model.n_obs
    steps = Z.shape[0]
    gains, p_diag, P_end = gain_sequence(model, P_start, steps)
    chunks, length = gains.shape[:2]
    padded = np.zeros((chunks * length, m))
    padded[:steps] = Z
    z = padded.reshape(chunks, length, m)

    # Pass 1: each chunk's transition matrix and its response from a zero start state.
    transition = np.broadcast_to(np.eye(n), (chunks, n, n)).copy()
    response = np.zeros((chunks, n))
    for i in range(length):
        K = gains[:, i]
        step = F - K @ (H @ F)
        transition = step @ transition
        response = _matvec(step, response) + _matvec(K, z[:, i])

    # Chain the chunk start states (C small steps), then pass 2 runs the recursion itself.
    x = np.empty((chunks, n))
    x[0] = x_start
    for c in range(1, chunks):
        x[c] = transition[c - 1] @ x[c - 1] + response[c - 1]
    states = np.empty((chunks, length, n))
    innovations = np.empty((chunks, length, m))
    for i in range(length):
        predicted = x @ F.T
        innovation = z[:, i] - predicted @ H.T
        x = predicted + _matvec(gains[:, i], innovation)
        states[:, i] = x
        innovations[:, i] = innovation
    return BlockResult(
        x=states.reshape(-1, n)[:steps],
        innovations=innovations.reshape(-1, m)[:steps],
        P_diag=p_diag,
        P=P_end,
    )
