"""The batch engine across missing rows: a block with NaN filtered in O(log N + sqrt N) numpy calls,
exactly as the row-by-row filter, however many gaps it has and however close together they are.

A missing row (NaN in every column) only predicts; a row with NaN cells updates with the rows of H
and R that are left (:func:`vgyro_gui.core.kalman.filter._exact_step` is the rule). After a gap the
gain does not return to its converged value for a long time (on the fusion's models it is still 1e-9
away from it 30,000 samples after a one-row gap), so with 1 % of the rows missing the gain never
settles, and gain sequences precomputed for each gap length from the steady state would not apply:
each gap starts from the perturbation the previous ones left. The covariances are therefore carried
exactly through every gap, by the Riccati maps of :mod:`~vgyro_gui.core.kalman.fast`:

1. The block is cut into items: the runs of complete rows and the events (runs of incomplete rows).
   Each item's map is composed from the 2^j-step maps, by the bits of its length, batched across
   items: the update map for a run, the prediction-only map (``G = 0``) for a gap of missing rows
   (so one gap map per length, the cache the doubling gives); events with NaN cells compose their
   rows' maps one by one.
2. The predicted covariance at every item start: the items' maps composed in pairs, the pairs in
   pairs, and so on down to a few maps applied in turn from the block's start; then, level by level
   back up, each pair's first map applied to the image before it (one batched apply per level).
3. The gains inside the runs: the first :data:`HEAD` steps of each run by the per-step Riccati
   recursion (batched across the runs), the rest cut into pieces of 2^:data:`LOG2_PIECE` steps at first
   (the length adapts, :data:`PROBE_SHARE`), whose starts come from the run's start by the doubling maps
   (batched by bit); the gains of every piece are
   interpolated between exact checkpoint gains where they pass the check of
   :mod:`~vgyro_gui.core.kalman.gain_interpolation`; the others are cut in halves and checked again
   (``refined_gains``), and what still fails at 8 steps runs the per-step Riccati recursion (batched).
   A missing row's gain is 0; a row with NaN cells has its own gain,
   from the covariance its event's rows carry to it.
4. The states: the linear recursion x_k = F x_{k-1} + K_k (z_k - H F x_{k-1}) with those gains
   (:func:`~vgyro_gui.core.kalman.kernels.filter_states`, compiled; a NaN sample enters as 0 with a
   zero gain column), for the block and, if given, a twin record with NaN in the same cells.

Why no gain sequences cached by gap length: from the steady state, the gain needs 30,000-100,000 steps
to come back within the engine's tolerance after a single missing row (measured on the fusion's VG1,
VG2 and 7-state comparison filters: still 1e-9 to 2e-8 away after 30,000), while with 1 % of the rows
missing a gap comes every ~200 rows; so no gap starts from the steady gain, and a cache keyed by
(pattern, length) would never be hit.

tests/core/test_kalman_gaps.py compares the states with filterpy's row-by-row loop (single missing
rows, bursts, gaps back to back, at the start and the end, NaN cells) to 1e-9 of each state's
standard deviation; tests/benchmarks/bench_fuse.py ``--gaps`` times ``fuse`` with 1 % of the rows
missing against the same record without gaps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.kalman import kernels
from vgyro_gui.core.kalman.fast import BlockResult, FilterEngine, RiccatiMap, as_records
from vgyro_gui.core.kalman.gain_interpolation import MIN_LOG2_LENGTH, refined_gains
from vgyro_gui.core.kalman.model import LinearGaussianModel
from vgyro_gui.core.kalman.products import solve_spd, symmetric, transposed

#: steps per piece of a run at the first block (log2; a power of two, at least 2^MIN_LOG2_LENGTH for the
#: interpolation): the gains of a piece are interpolated as one chunk, and runs are cut into pieces
LOG2_PIECE = 6
#: the longest pieces tried (log2): runs between gaps are ~200 rows with 1 % of the rows missing
MAX_LOG2_PIECE = 7
#: the share of a block's pieces passing the interpolation check at their full length above which the
#: next block tries pieces twice as long. Pieces of one length are kept while more than half of them pass
#: (a failed piece costs its own interpolation on top of its two halves', so below half the halves alone
#: are cheaper); a length given up is not tried again by that engine. Measured with 1 % of the rows
#: missing: VG1 and VG2 pass 99 % at 64 steps and 90 % at 128, the 7-state comparison filter 98 % at
#: 32 steps, 42 % at 64
PROBE_SHARE = 0.9
#: steps at the start of each run that run the per-step recursion before its pieces: right after a gap
#: the gain changes too fast for the interpolation (measured on the fusion's VG2 model with 1 % of the
#: rows missing: without a head the first piece of nearly every run failed the check, 310 of 1180, and
#: ran the per-step recursion for 64 steps; with 4 steps of head none did)
LOG2_HEAD = 2
HEAD = 1 << LOG2_HEAD


@dataclass(frozen=True)
class _Items:
    """The runs of complete rows and the events of a block, in row order."""

    start: np.ndarray  # (I,) first row of each item
    length: np.ndarray  # (I,) rows of each item
    complete: np.ndarray  # (I,) bool: a run of complete rows (else an event)
    gap: np.ndarray  # (I,) bool: an event of missing rows only

    @classmethod
    def of(cls, present: np.ndarray) -> _Items:
        """The items of a block from its ``present`` cells (N, m)."""
        complete = np.asarray(present.all(axis=1))
        edges = np.flatnonzero(complete[1:] != complete[:-1]) + 1
        start = np.r_[0, edges]
        length = np.diff(np.r_[start, complete.size])
        missing = ~np.asarray(present.any(axis=1))
        whole_gap = np.add.reduceat(missing.astype(np.int64), start) == length
        return cls(start, length, complete[start], whole_gap & ~complete[start])


class GapEngine:
    """The filter of one model across missing rows; keeps its gap maps between blocks.

    Parameters
    ----------
    engine : FilterEngine
        The model's batch engine (its doubling maps, gains and state recursion).
    """

    def __init__(self, engine: FilterEngine) -> None:
        self.engine = engine
        model = engine.model
        self._predict_maps = [RiccatiMap(model.F, np.zeros_like(model.F), model.state_noise)]
        self._row_maps: dict[bytes, RiccatiMap] = {}
        self._log2_piece = LOG2_PIECE  # the next block's piece length (log2), see PROBE_SHARE
        self._longest = MAX_LOG2_PIECE  # the longest still to be tried

    def _predict_map(self, j: int) -> RiccatiMap:
        """The map of 2^j prediction-only steps (missing rows)."""
        while len(self._predict_maps) <= j:
            self._predict_maps.append(self._predict_maps[-1].then(self._predict_maps[-1]))
        return self._predict_maps[j]

    def _row_map(self, present: np.ndarray) -> RiccatiMap:
        """The one-step map of a row with the measurements ``present`` (m,) bool."""
        key = present.tobytes()
        if key not in self._row_maps:
            model = self.engine.model
            H, R = model.H[present], model.R[np.ix_(present, present)]
            G = np.linalg.solve(R, H).T @ H if present.any() else np.zeros_like(model.F)
            self._row_maps[key] = RiccatiMap(model.F, symmetric(G), model.state_noise)
        return self._row_maps[key]

    def _item_maps(self, items: _Items, present: np.ndarray) -> RiccatiMap:
        """The maps (I stacked) of the items, composed by the bits of their lengths (once per length:
        single missing rows, 1 s bursts and runs often share theirs)."""
        n = self.engine.model.n_states
        count = items.start.size
        A = np.broadcast_to(np.eye(n), (count, n, n)).copy()
        G, W = np.zeros((count, n, n)), np.zeros((count, n, n))
        for kind, doubling in ((items.complete, self.engine.doubling_map), (items.gap, self._predict_map)):
            chosen = np.flatnonzero(kind)
            if chosen.size:
                lengths, which = np.unique(items.length[chosen], return_inverse=True)
                maps = _length_maps(lengths, doubling, n)
                A[chosen], G[chosen], W[chosen] = maps.A[which], maps.G[which], maps.W[which]
        for i in np.flatnonzero(~items.complete & ~items.gap):  # events with NaN cells: row by row
            composed = RiccatiMap(A[i], G[i], W[i])
            for row in range(items.start[i], items.start[i] + items.length[i]):
                composed = composed.then(self._row_map(present[row]))
            A[i], G[i], W[i] = composed.A, composed.G, composed.W
        return RiccatiMap(A, G, W)

    def block(
        self, x_start: np.ndarray, P_start: np.ndarray, Z: np.ndarray
    ) -> tuple[BlockResult, np.ndarray]:
        """Filter ``Z`` (N x m, N >= 1, NaN = not measured) from the filtered ``x_start``, ``P_start``.

        ``Z`` may also be a stack of r records (N, r, m) with NaN in the same cells, filtered from their
        own states (r, n) with the one set of gains (as :meth:`FilterEngine.block`).

        Returns the block's result (``exact_steps`` = N: no step used the converged gain) and the
        predicted covariance at each item start (for :meth:`variances`)."""
        engine, model = self.engine, self.engine.model
        streams, x_first = as_records(Z, x_start)
        present = ~np.isnan(streams[:, 0])
        items = _Items.of(present)
        X0 = engine.predicted(P_start)
        starts = _images(self._item_maps(items, present), X0)  # (I + 1, n, n): item starts, end
        gains = np.zeros((Z.shape[0], model.n_states, model.n_obs))
        riccati = self._run_gains(items, starts[:-1], gains)
        X_last = self._event_gains(items, starts[:-1], present, gains)
        z = np.where(present[:, None], streams, 0.0)
        states = kernels.filter_states(model.F, model.H, gains[None], z, x_first)
        last = Z.shape[0] - 1
        if X_last is None:  # the last row is in a run: the covariance one step before its end
            X_last = engine.advance(starts[-2], int(items.length[-1]) - 1)
        K_last = gains[last]
        P = engine.joseph(X_last, K_last) if present[last].any() else X_last
        x = states if Z.ndim == 3 else states[:, 0]
        return BlockResult(x, P, Z.shape[0], K_last, riccati), starts

    def _run_gains(self, items: _Items, starts: np.ndarray, gains: np.ndarray) -> int:
        """Fill the gains of the runs' rows; the number of rows whose gains came from the per-step
        Riccati recursion."""
        engine = self.engine
        runs = np.flatnonzero(items.complete)
        if runs.size == 0:
            return 0
        first, length, X = items.start[runs], items.length[runs], starts[runs]
        head = np.minimum(length, HEAD)
        kernels.scatter_gains(gains, first, head, engine.riccati_pass(X, HEAD)[0])
        rest = np.flatnonzero(length > HEAD)
        if rest.size == 0:
            return int(head.sum())
        first, length = first[rest] + HEAD, length[rest] - HEAD
        X = engine.doubling_map(LOG2_HEAD).apply(X[rest])
        log2_piece = self._log2_piece
        piece = 1 << log2_piece
        pieces = -(-length // piece)
        owner = np.repeat(np.arange(rest.size), pieces)
        index = np.arange(owner.size) - np.repeat(np.cumsum(pieces) - pieces, pieces)  # piece within its run
        X = X[owner]
        for j in range(int(index.max()).bit_length()):
            chosen = np.flatnonzero(index >> j & 1)
            X[chosen] = engine.doubling_map(log2_piece + j).apply(X[chosen])
        piece_first = first[owner] + index * piece
        steps = np.minimum(piece, first[owner] + length[owner] - piece_first)
        if engine.interpolate:
            half = engine.doubling_map(log2_piece - 1).apply(X)
            piece_gains, riccati, passed = refined_gains(engine, X, half, log2_piece)
            self._next_piece_length(log2_piece, passed)
        else:
            piece_gains, riccati = engine.riccati_pass(X, piece)[0], int(steps.sum())
        kernels.scatter_gains(gains, piece_first, steps, piece_gains)
        return int(head.sum()) + riccati

    def _next_piece_length(self, log2_piece: int, passed: float) -> None:
        """The next block's piece length from the share of this block's pieces that ``passed`` the check
        at their full length 2^log2_piece (:data:`PROBE_SHARE`)."""
        if passed < 0.5 and log2_piece > MIN_LOG2_LENGTH:
            self._log2_piece = self._longest = log2_piece - 1
        elif passed >= PROBE_SHARE and log2_piece < self._longest:
            self._log2_piece = log2_piece + 1

    def _event_gains(
        self, items: _Items, starts: np.ndarray, present: np.ndarray, gains: np.ndarray
    ) -> np.ndarray | None:
        """Fill the gains of the rows with NaN cells (missing rows keep 0); the predicted covariance
        before the block's last row if that row is in an event, else ``None``."""
        engine = self.engine
        X_last = None
        for i in np.flatnonzero(~items.complete):
            start, length = int(items.start[i]), int(items.length[i])
            last_item = i == items.start.size - 1
            if items.gap[i]:
                if last_item:
                    X_last = self._predicted_over(starts[i], length - 1)
                continue
            X = starts[i]
            for row in range(start, start + length):
                if present[row].any():
                    gains[row][:, present[row]] = _partial_gain(engine.model, X, present[row])
                if row == start + length - 1 and last_item:
                    X_last = X
                X = self._row_map(present[row]).apply(X)
        return X_last

    def _predicted_over(self, X: np.ndarray, steps: int) -> np.ndarray:
        """The predicted covariance after ``steps`` missing rows from the predicted ``X``."""
        for j in range(steps.bit_length()):
            if steps >> j & 1:
                X = self._predict_map(j).apply(X)
        return X

    def variances(self, starts: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Filtered variances (N, n) of the block whose item starts :meth:`block` returned, by the exact
        recursion over every row."""
        engine = self.engine
        present = ~np.isnan(Z)
        items = _Items.of(present)
        out = np.empty((Z.shape[0], engine.model.n_states))
        for i, (start, length) in enumerate(zip(items.start.tolist(), items.length.tolist())):
            if items.complete[i]:
                out[start : start + length] = engine.variances_from(starts[i], length)
                continue
            X = starts[i]
            for row in range(start, start + length):
                if present[row].any():
                    K = np.zeros((engine.model.n_states, engine.model.n_obs))
                    K[:, present[row]] = _partial_gain(engine.model, X, present[row])
                    out[row] = np.diagonal(engine.joseph(X, K))
                else:
                    out[row] = np.diagonal(X)
                X = self._row_map(present[row]).apply(X)
        return out


def _length_maps(lengths: np.ndarray, doubling: Callable[[int], RiccatiMap], n: int) -> RiccatiMap:
    """The maps (U stacked) of ``lengths`` (U,) steps, composed from ``doubling(j)`` (the 2^j-step map)
    by the bits of each length, lowest first."""
    A = np.broadcast_to(np.eye(n), (lengths.size, n, n)).copy()
    G, W = np.zeros_like(A), np.zeros_like(A)
    for j in range(int(lengths.max()).bit_length()):
        chosen = np.flatnonzero(lengths >> j & 1)
        if chosen.size:
            both = RiccatiMap(A[chosen], G[chosen], W[chosen]).then(doubling(j))
            A[chosen], G[chosen], W[chosen] = both.A, both.G, both.W
    return RiccatiMap(A, G, W)


def _partial_gain(model: LinearGaussianModel, X: np.ndarray, present: np.ndarray) -> np.ndarray:
    """The gain (n, p) of the ``present`` measurements (p of them) from the predicted ``X``."""
    H, R = model.H[present], model.R[np.ix_(present, present)]
    HX = H @ X
    return transposed(solve_spd((HX @ H.T + R)[None], HX[None])[0])


def _images(maps: RiccatiMap, X0: np.ndarray) -> np.ndarray:
    """X0 and its images (I + 1, n, n) under the first 1, 2, ..., I of the stacked maps."""
    images = np.empty((maps.A.shape[0] + 1, *X0.shape))
    images[0] = X0
    _fill(maps, images)
    return images


#: maps chained one by one (a small apply each) at the bottom of :func:`_fill`'s halving
CHAINED_MAPS = 8


def _fill(maps: RiccatiMap, images: np.ndarray) -> None:
    """``images[i + 1]`` = the i-th of the stacked ``maps`` applied to ``images[i]``, from ``images[0]``.

    The maps are composed in pairs (one batched composition) and the pairs' images filled the same way,
    halving until at most :data:`CHAINED_MAPS` are left, which are applied in turn; then the first map
    of each pair is applied to the image before it (one batched apply per level). So a block's items
    cost about log2(I) batched numpy calls instead of a Python loop over them (the pairs' maps span
    up to the whole block, as the engine's own doubling maps do)."""
    count = maps.A.shape[0]
    if count <= CHAINED_MAPS:
        _chain(maps, images)
        return
    pairs = count // 2
    even = RiccatiMap(maps.A[0 : 2 * pairs : 2], maps.G[0 : 2 * pairs : 2], maps.W[0 : 2 * pairs : 2])
    odd = RiccatiMap(maps.A[1 : 2 * pairs : 2], maps.G[1 : 2 * pairs : 2], maps.W[1 : 2 * pairs : 2])
    paired = images[0 : 2 * pairs + 1 : 2]
    _fill(even.then(odd), paired)
    images[0 : 2 * pairs + 1 : 2] = paired
    images[1 : 2 * pairs : 2] = even.apply(images[0 : 2 * pairs - 1 : 2])
    if count % 2:
        last = RiccatiMap(maps.A[-1], maps.G[-1], maps.W[-1])
        images[-1] = last.apply(images[-2])


def _chain(maps: RiccatiMap, images: np.ndarray) -> None:
    """``images[i + 1]`` = the i-th of the stacked ``maps`` applied to ``images[i]``, in turn from
    ``images[0]`` (RiccatiMap.apply, lean)."""
    X = images[0]
    At = transposed(maps.A)
    diagonal = np.arange(X.shape[0])
    for i in range(maps.A.shape[0]):
        inner = maps.G[i] @ X
        inner[diagonal, diagonal] += 1.0
        X = maps.A[i] @ X @ np.linalg.solve(inner, At[i]) + maps.W[i]
        images[i + 1] = X = 0.5 * (X + X.T)
