"""The batch engine behind :func:`vgyro_gui.core.kalman.filter.run_filter`: the Kalman filter's covariances
and gains with O(sqrt N) numpy calls, no per-step covariance once the gain has converged, and the states
in one compiled loop (:mod:`~vgyro_gui.core.kalman.kernels`).

A textbook filter makes ~15 small numpy calls per sample, so 90,000 samples cost seconds of interpreter
overhead. This engine computes the same recursion (predict with F and G Q G^T, update with the Joseph
form, see :meth:`FilterEngine._joseph`) but reorders the work so that every numpy call processes many
time steps at once:

1. A block of N samples is cut into C chunks of L steps (L a power of two, about sqrt(N) / 2).
2. The predicted covariance at every chunk start, at every half-chunk and at the last sample comes from
   the Riccati map of 2^j steps, ``X -> W + A X (I + G X)^-1 A^T``, composed by repeated squaring (the
   doubling algorithm; no Hamiltonian matrix powers, so no exponential growth). The maps depend on the
   model only and are computed once per filter.
3. The gain never depends on the data, and in the paper's models it converges although the covariance does
   not (the sum of the biases against omega is unobservable, so that part of P grows without bound). Where
   the exact gains at all checkpoints from a chunk start to the block's end agree with the gain of the last
   sample to :data:`GAIN_TOLERANCE`, the rest of the block runs with that constant gain as a linear
   time-invariant recursion (:func:`~vgyro_gui.core.kalman.kernels.steady_states`). Between checkpoints the
   gain is assumed to stay within the same tolerance: a converging gain changes over thousands of steps,
   and checkpoints are sqrt(N) / 4 steps apart (64 for run_filter's segments). Measured on the paper's
   models: the gain settles after ~45,000 samples at 100 Hz, so a 90,000-sample record runs half of it
   time-invariant.
4. Before that, each sample has its own gain. Where the gain changes slowly (the ARMA model fitted
   to real data keeps it changing for hours), the gains of a chunk are interpolated between exact
   checkpoint gains and checked against further exact ones
   (:mod:`~vgyro_gui.core.kalman.gain_interpolation`; 2x-2.4x faster per block on the 8 h VG2 and
   7-state comparison filters). The chunks that fail the check, e.g. in the first thousands of samples
   from P0, run the covariance recursion L steps vectorised across the chunks. The linear state
   recursion x_k = F x_{k-1} + K_k (z_k - H F x_{k-1}) then runs step by step over those gains
   (:func:`~vgyro_gui.core.kalman.kernels.filter_states`, compiled; measured over 2.9e6 samples of a
   slow VG2-like model: 0.33-0.41 s against 1.77 s for the chunked numpy form it replaced, which needed
   a transition and a zero-start response per chunk and two passes).

The filtered variances are only computed when asked (:meth:`FilterEngine.variances`, the exact
recursion over every step). tests/core/test_kalman.py compares the states with filterpy to 1e-9 of each
state's standard deviation, on records that do and do not reach the constant gain;
tests/core/test_kalman_interpolation.py does so on a slowly converging model, and compares it with the
per-step path (``interpolate=False``) to 1e-10.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from vgyro_gui.core.kalman import kernels
from vgyro_gui.core.kalman.gain_interpolation import MIN_LOG2_LENGTH, refined_gains
from vgyro_gui.core.kalman.products import solve_spd, symmetric, times, transposed

if TYPE_CHECKING:
    from vgyro_gui.core.kalman.model import LinearGaussianModel

#: Largest difference between the exact gain of a step and the constant gain that replaces it, relative
#: to the largest gain of the same state. The states then differ from the exact filter by a few times
#: this, relative to their standard deviation (measured: 3e-11 on the paper's models, bench_kalman.py).
GAIN_TOLERANCE = 2e-11
#: relative change of the gain per doubling below which :meth:`FilterEngine.converged_gain` may stop
CONVERGENCE = 1e-10
#: largest relative change per doubling still accepted as converged
CONVERGENCE_LIMIT = 1e-7
#: most doublings tried (2^50 steps)
MAX_DOUBLINGS = 50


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
        return cls(model.F, symmetric(HtRinv @ model.H), model.state_noise)

    def then(self, later: RiccatiMap) -> RiccatiMap:
        """The map that applies ``self`` first, then ``later`` (either may be a stack of maps, (C, n, n)
        each matrix: the maps composed pairwise)."""
        return RiccatiMap(*kernels.riccati_then((self.A, self.G, self.W), (later.A, later.G, later.W)))

    def apply(self, X: np.ndarray) -> np.ndarray:
        """The image of the predicted covariance ``X`` (n x n, or a stack of them; the map may be a
        stack of as many maps)."""
        return kernels.riccati_apply(self.A, self.G, self.W, X)


@dataclass(frozen=True)
class BlockResult:
    """The filter over one block of samples (see :meth:`FilterEngine.block`)."""

    x: np.ndarray  # (N, n) filtered states
    P: np.ndarray  # (n, n) filtered covariance after the last sample
    exact_steps: int  # samples filtered with their own gain; the rest used the converged gain
    gain: np.ndarray  # (n, m) the gain of the last sample
    riccati_steps: int  # of exact_steps, those whose gain came from the per-step Riccati recursion (the
    # others: interpolated between exact checkpoint gains, see gain_interpolation)


class FilterEngine:
    """The batch filter of one model; keeps the model's 2^j-step Riccati maps between blocks.

    Parameters
    ----------
    model : LinearGaussianModel
        The model (its ``x0``, ``P0`` are not used: every call gives its own start).
    interpolate : bool
        Interpolate the gains of slowly varying chunks between exact checkpoints where they pass the check
        of :mod:`~vgyro_gui.core.kalman.gain_interpolation` (default); ``False``: the per-step Riccati
        recursion for every chunk that has not converged (the reference the tests and benchmark compare with).
    """

    def __init__(self, model: LinearGaussianModel, interpolate: bool = True) -> None:
        self.model = model
        self.interpolate = interpolate
        self._maps = [RiccatiMap.one_step(model)]
        self._Ht = transposed(model.H)
        self._Ft = transposed(model.F)
        self._HFt = transposed(model.H @ model.F)

    def doubling_map(self, j: int) -> RiccatiMap:
        """The Riccati map of 2^j steps."""
        while len(self._maps) <= j:
            self._maps.append(self._maps[-1].then(self._maps[-1]))
        return self._maps[j]

    def advance(self, X: np.ndarray, steps: int) -> np.ndarray:
        """The predicted covariance ``steps`` >= 0 steps after ``X``."""
        for j in range(steps.bit_length()):
            if steps >> j & 1:
                X = self.doubling_map(j).apply(X)
        return X

    def _gains_t(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Transposed gains K^T = S^-1 H X (C, m, n) of predicted covariances X (C, n, n), and H X."""
        HX = self.model.H @ X
        return solve_spd(times(HX, self._Ht) + self.model.R, HX), HX

    def gains(self, X: np.ndarray) -> np.ndarray:
        """Kalman gains (C, n, m) of a stack of predicted covariances X (C, n, n)."""
        return transposed(self._gains_t(X)[0])

    def joseph(self, X: np.ndarray, K: np.ndarray) -> np.ndarray:
        """Filtered covariance(s) from predicted X (C, n, n) and gain K (C, n, m), by the Joseph form."""
        return self._joseph(X, self.model.H @ X, K, transposed(K))

    def _joseph(self, X: np.ndarray, HX: np.ndarray, K: np.ndarray, KT: np.ndarray) -> np.ndarray:
        """The Joseph form (I - K H) X (I - K H)^T + K R K^T, evaluated as A X - (A X H^T - K R) K^T
        with A X = X - K (H X): the same polynomial in K, so an error in K still enters only to second
        order, but four matrix products and no transposed copy of A (X is symmetric)."""
        AX = X - K @ HX
        return symmetric(AX - (times(AX, self._Ht) - times(K, self.model.R)) @ KT)

    def chunk_starts(self, X_first: np.ndarray, log2_length: int, chunks: int) -> np.ndarray:
        """Predicted covariances (chunks, n, n) at steps 0, L, 2L, ... (L = 2^log2_length) after
        ``X_first``, batched as a binary tree (about log2(chunks) stacked map applications)."""
        starts = np.empty((chunks, *X_first.shape))
        starts[0] = X_first
        filled, j = 1, log2_length
        while filled < chunks:
            take = min(filled, chunks - filled)
            starts[filled : filled + take] = self.doubling_map(j).apply(starts[:take])
            filled, j = filled + take, j + 1
        return starts

    def riccati_pass(
        self, starts: np.ndarray, length: int, variances: bool = False, full: bool = False
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Gains (L, C, n, m) of ``length`` steps from each predicted covariance in ``starts`` (C, n, n),
        and the filtered variances (L, C, n) if ``variances``, or the whole filtered covariances
        (L, C, n, n) if ``full`` (step-major: [i, c] is step c L + i)."""
        F, W = self.model.F, self.model.state_noise
        chunks, n = starts.shape[:2]
        gains = np.empty((length, chunks, n, self.model.n_obs))
        kept: np.ndarray | None = None
        if full:
            kept = np.empty((length, chunks, n, n))
        elif variances:
            kept = np.empty((length, chunks, n))
        X = starts
        for i in range(length):
            KT, HX = self._gains_t(X)
            K = transposed(KT)
            P = self._joseph(X, HX, K, KT)
            gains[i] = K
            if kept is not None:
                kept[i] = P if full else np.diagonal(P, axis1=-2, axis2=-1)
            X = times(F @ P, self._Ft) + W
        return gains, kept

    def _chunking(self, steps: int) -> tuple[int, int]:
        log2_length = max(0, (steps - 1).bit_length() // 2 - 1)
        return log2_length, -(-steps // (1 << log2_length))

    def predicted(self, P: np.ndarray) -> np.ndarray:
        """The predicted covariance F P F^T + G Q G^T one step after the filtered ``P``."""
        return symmetric(self.model.F @ P @ self.model.F.T + self.model.state_noise)

    def variances(self, P_start: np.ndarray, steps: int) -> np.ndarray:
        """Filtered variances (steps, n) of ``steps`` >= 1 samples from the filtered ``P_start``, by the
        exact recursion over every step."""
        return self.variances_from(self.predicted(P_start), steps)

    def variances_from(self, X_first: np.ndarray, steps: int) -> np.ndarray:
        """Filtered variances (steps, n) of ``steps`` >= 1 samples from the predicted covariance
        ``X_first`` before the first of them."""
        log2_length, chunks = self._chunking(steps)
        starts = self.chunk_starts(X_first, log2_length, chunks)
        _, p_diag = self.riccati_pass(starts, 1 << log2_length, variances=True)
        assert p_diag is not None
        return _chunk_order(p_diag)[:steps]

    def covariances(self, P_start: np.ndarray, steps: int) -> np.ndarray:
        """Filtered covariances (steps, n, n) of ``steps`` >= 1 samples from the filtered ``P_start``."""
        log2_length, chunks = self._chunking(steps)
        starts = self.chunk_starts(self.predicted(P_start), log2_length, chunks)
        _, P = self.riccati_pass(starts, 1 << log2_length, full=True)
        assert P is not None
        return _chunk_order(P)[:steps]

    def converged_gain(self, P_start: np.ndarray) -> np.ndarray:
        """The gain (n, m) the filter converges to from the filtered covariance ``P_start``.

        Found by doubling: the predicted covariance 2^(j+1) - 1 steps on, j = 0, 1, ...; the gain kept is
        the one that changes least (relative to its largest entry) from one doubling to the next. The
        doubling stops once that change has fallen below :data:`CONVERGENCE` and starts to grow again:
        the covariance itself need not converge (the paper's models have an unobservable direction that
        grows without bound), and its rounding error grows with it.

        Raises
        ------
        ValueError
            When the gain changes by more than :data:`CONVERGENCE_LIMIT` between all doublings tried.
        """
        X = self.predicted(P_start)
        K = self.gains(X[None])[0]
        best, best_change = K, np.inf
        for j in range(MAX_DOUBLINGS):
            X = self.doubling_map(j).apply(X)
            K_next = self.gains(X[None])[0]
            change = float(np.abs(K_next - K).max()) / (float(np.abs(K_next).max()) or 1.0)
            if change < best_change:
                best, best_change = K_next, change
            elif best_change < CONVERGENCE:
                break
            K = K_next
        if best_change > CONVERGENCE_LIMIT:
            raise ValueError(f"the Kalman gain does not converge (changes by {best_change:.1e} per doubling)")
        return best

    def _converged_from(
        self, starts: np.ndarray, half: np.ndarray | None, log2_length: int, steps: int, K_last: np.ndarray
    ) -> int:
        """The first chunk from which every checkpoint gain (chunk starts (C, n, n) and half-chunks
        ``half``) up to the block's end is within :data:`GAIN_TOLERANCE` of ``K_last``; C if none."""
        checkpoints = [starts] if half is None else [starts, half]
        scale = np.abs(K_last).max(axis=1, keepdims=True)
        scale = np.where(scale > 0, scale, np.abs(K_last).max() or 1.0)
        deviation = np.stack([(np.abs(self.gains(X) - K_last) / scale).max(axis=(1, 2)) for X in checkpoints])
        if log2_length:  # a half-chunk point past the last sample does not count
            offsets = np.arange(len(starts)) * (1 << log2_length) + (1 << (log2_length - 1))
            deviation[1, offsets >= steps] = 0.0
        bad = np.flatnonzero((deviation > GAIN_TOLERANCE).any(axis=0))
        return int(bad[-1]) + 1 if bad.size else 0

    def _per_step_gains(
        self, starts: np.ndarray, half: np.ndarray | None, log2_length: int, chunks: int
    ) -> tuple[np.ndarray, int]:
        """Gains (L, C, n, m) of the first ``chunks`` chunks (step-major, as :meth:`riccati_pass`),
        interpolated where they pass the check of :mod:`~vgyro_gui.core.kalman.gain_interpolation`
        (chunks that fail cut in halves and checked again), and how many of their steps ran the per-step
        recursion. ``starts`` and ``half`` are the predicted covariances at the chunk starts and
        half-chunks."""
        length = 1 << log2_length
        if not self.interpolate or half is None or log2_length < MIN_LOG2_LENGTH:
            return self.riccati_pass(starts[:chunks], length)[0], chunks * length
        refined = refined_gains(self, starts[:chunks], half[:chunks], log2_length)
        return refined.gains, refined.riccati_steps

    def block(self, x_start: np.ndarray, P_start: np.ndarray, Z: np.ndarray) -> BlockResult:
        """Filter the samples ``Z`` (N x m, N >= 1) from the filtered ``x_start`` and ``P_start``.

        ``Z`` may also be a stack of r records (N, r, m) filtered from their own states ``x_start``
        (r, n) with the one set of gains (the gains depend on the model and ``P_start`` only): the
        result's ``x`` is then (N, r, n), each record's states as its own call would give them."""
        streams, x_first = as_records(Z, x_start)
        steps = Z.shape[0]
        log2_length, chunks = self._chunking(steps)
        length = 1 << log2_length
        starts = self.chunk_starts(self.predicted(P_start), log2_length, chunks)
        half = self.doubling_map(log2_length - 1).apply(starts) if log2_length else None
        X_last = self.advance(starts[chunks - 1], steps - 1 - (chunks - 1) * length)
        K_last = self.gains(X_last[None])[0]
        exact_chunks = self._converged_from(starts, half, log2_length, steps, K_last)
        exact = min(steps, exact_chunks * length)
        states = np.empty((steps, *x_first.shape))
        riccati = 0
        if exact:
            gains, riccati = self._per_step_gains(starts, half, log2_length, exact_chunks)
            riccati = min(exact, riccati)
            model = self.model
            states[:exact] = kernels.filter_states(
                model.F, model.H, gains.swapaxes(0, 1), streams[:exact], x_first
            )
        if exact < steps:
            x_from = states[exact - 1] if exact else x_first
            states[exact:] = self._steady_states(K_last, streams[exact:], x_from)
        x = states if Z.ndim == 3 else states[:, 0]
        return BlockResult(x, self.joseph(X_last, K_last), exact, K_last, riccati)

    def steady_block(
        self, x_start: np.ndarray, P_start: np.ndarray, Z: np.ndarray, K: np.ndarray
    ) -> BlockResult:
        """Filter ``Z`` (N x m, N >= 1; or a stack (N, r, m) from states (r, n), as :meth:`block`) with
        the constant gain ``K`` of a filter that has converged
        (:class:`~vgyro_gui.core.kalman.filter.StreamingFilter` keeps it once a block reached it). The
        covariance is still carried (by the doubling maps) for what follows, e.g. a gap."""
        streams, x_first = as_records(Z, x_start)
        states = self._steady_states(K, streams, x_first)
        X_last = self.advance(self.predicted(P_start), Z.shape[0] - 1)
        return BlockResult(states if Z.ndim == 3 else states[:, 0], self.joseph(X_last, K), 0, K, 0)

    def innovations(self, x_start: np.ndarray, states: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """``Z[k] - H F x[k-1]`` (N, m) of the states (N, n) filtered over ``Z`` from ``x_start``."""
        previous = np.vstack([x_start[None], states[:-1]])
        return Z - times(previous, self._HFt)

    def _steady_states(self, K: np.ndarray, Z: np.ndarray, x_from: np.ndarray) -> np.ndarray:
        """States (N, r, n) of the constant-gain recursion over records Z (N, r, m) from x_from (r, n)."""
        return kernels.steady_states(self.model.F - K @ self.model.H @ self.model.F, K, Z, x_from)


def as_records(Z: np.ndarray, x_start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Samples (N, m) or a stack of records (N, r, m) as a stack (N, r, m), and their states (r, n)."""
    if Z.ndim == 3:
        return Z, np.asarray(x_start).reshape(Z.shape[1], -1)
    return Z[:, None], np.asarray(x_start)[None]


def _chunk_order(steps_major: np.ndarray) -> np.ndarray:
    """(L, C, ...) arrays indexed [i, c] for step c L + i, as (C L, ...) in step order."""
    return steps_major.swapaxes(0, 1).reshape(-1, *steps_major.shape[2:])
