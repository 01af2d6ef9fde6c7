"""Per-step Kalman gains of a slowly varying filter, interpolated between exact checkpoint gains and
verified at further exact checkpoints, instead of the per-step Riccati recursion.

Where the gain has not converged but changes slowly (the paper's ARMA model: an AR root 1.8e-6 inside
the unit circle, a time constant of ~5e5 samples; the Gauss-Markov comparison model likewise), the gain
is a smooth function of the step index: a sum of slowly decaying modes. The engine already has exact
predicted covariances at every chunk start (:meth:`FilterEngine.chunk_starts`); the doubling maps give
them, batched, at any offset 2^j from those. So, for a block cut into chunks of L steps:

1. Nodes: the exact gains at steps j h, h = L / 4 (chunk starts, quarter, half and three-quarter
   points, and the start of the chunk after the last).
2. Every step's gain from the cubic (4-point Lagrange) interpolation through the nodes around its
   interval [j h, (j + 1) h) (the nodes j-1 .. j+2; one-sided at the ends of the block).
3. The check: the exact gain at the midpoint of every interval, against the interpolated one. A chunk
   keeps its interpolated gains only if, in every one of its intervals, they agree to
   :data:`INTERPOLATION_TOLERANCE`; the others run the exact per-step recursion
   (:meth:`FilterEngine.riccati_pass`).

Why the midpoints bound the whole interval: the interpolation error in an interval is
``w(t) h^4 K''''(xi) / 24`` with ``w(t) = (t + 1) t (t - 1) (t - 2)`` (t in [0, 1)), whose largest
magnitude in the interval is at its midpoint (0.5625; at the block's ends, with the one-sided
stencils, the largest is within 7 % of the midpoint's). Where K'''' changes little within h steps the
midpoint error is the interval's largest error to that factor; a gain mode fast enough to change
K'''' within h steps (a time constant below h / ln 2) makes the midpoint error of that mode ~5x its
size, so it passes the check only once it has decayed below the tolerance itself.

The tolerance: the exact engine's own gains are not exact to better than the rounding of the
predicted covariance they come from. Its unobservable part (the sum of the biases against omega)
grows without bound, and ``H X`` cancels it: measured on the 8 h VG2 and 7-state comparison filters,
the per-step recursion's gain at a half-chunk and the doubling map's gain at the same step differ by
1e-11 .. 1.8e-11 of the largest gain entry (tests/benchmarks/bench_kalman.py prints this). The
interpolation is held to a few times that. The states then differ from the exact per-step path by
about the same relative amount of each state's standard deviation (measured and tested: below 1e-10;
tests/core/test_kalman_interpolation.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vgyro_gui.core.kalman.fast import FilterEngine

#: nodes per chunk (the node spacing is L / NODES_PER_CHUNK steps)
NODES_PER_CHUNK = 4
#: largest difference between an interpolated and the exact gain at an interval's midpoint, relative to
#: the largest entry of the gains at the interval's nodes (5x the engine's rounding level, see the module
#: docstring)
INTERPOLATION_TOLERANCE = 1e-10
#: shortest chunk (steps) interpolated: the node spacing must leave a midpoint (h >= 2)
MIN_LOG2_LENGTH = 3


def lagrange_weights(offsets: np.ndarray) -> np.ndarray:
    """Weights (len(offsets), 4) of the cubic through nodes at 0, 1, 2, 3, evaluated at ``offsets``."""
    weights = np.ones((offsets.size, 4))
    for q in range(4):
        for r in range(4):
            if r != q:
                weights[:, q] *= (offsets - r) / (q - r)
    return weights


def node_covariances(engine: FilterEngine, starts: np.ndarray, half: np.ndarray, log2_length: int) -> np.ndarray:
    """Predicted covariances (4 C + 1, n, n) at steps j L / 4, from those at the chunk starts (C + 1, n, n)
    and the half-chunks (C, n, n)."""
    chunks = half.shape[0]
    quarter = engine.doubling_map(log2_length - 2)
    nodes = np.empty((NODES_PER_CHUNK * chunks + 1, *starts.shape[1:]))
    nodes[0:-1:4] = starts[:chunks]
    nodes[1::4] = quarter.apply(starts[:chunks])
    nodes[2::4] = half
    nodes[3::4] = quarter.apply(half)
    nodes[-1] = starts[chunks]
    return nodes


def interpolated_gains(
    engine: FilterEngine, nodes: np.ndarray, node_gains: np.ndarray, log2_length: int, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Interpolated gains of C = (len(nodes) - 1) / 4 chunks of L = 2^log2_length steps, and which chunks
    passed the check (see the module docstring).

    Parameters
    ----------
    engine : FilterEngine
        The filter (its doubling maps and gains).
    nodes, node_gains : (4 C + 1, n, n), (4 C + 1, n, m) ndarray
        Predicted covariances and their gains at steps j L / 4 (:func:`node_covariances`).
    log2_length : int
        log2 of the chunk length L, at least :data:`MIN_LOG2_LENGTH`.
    steps : int
        Steps of the block: intervals starting at or after it are not checked.

    Returns
    -------
    gains : (L, C, n, m) ndarray
        Interpolated gains, step-major ([i, c] is step c L + i), as :meth:`FilterEngine.riccati_pass`.
    smooth : (C,) bool ndarray
        The chunks whose every interval passed the check.
    """
    intervals = nodes.shape[0] - 1
    chunks = intervals // NODES_PER_CHUNK
    spacing = 1 << (log2_length - 2)
    n, m = node_gains.shape[1:]
    first = np.clip(np.arange(intervals) - 1, 0, intervals - 3)  # first of the four nodes used
    stencil = np.arange(intervals) - first  # 0, 1 or 2: where the interval lies among them
    windows = node_gains.reshape(-1, n * m)[first[:, None] + np.arange(4)]  # (J, 4, n m)
    at_steps = np.stack([lagrange_weights(s + np.arange(spacing) / spacing) for s in range(3)])
    gains = at_steps[stencil] @ windows  # (J, h, n m)
    gains = gains.reshape(chunks, NODES_PER_CHUNK * spacing, n, m).swapaxes(0, 1)
    at_midpoints = lagrange_weights(np.arange(3) + 0.5)[stencil]  # (J, 4)
    predicted = np.einsum("jq,jqk->jk", at_midpoints, windows)
    exact = engine.gains(engine.doubling_map(log2_length - 3).apply(nodes[:-1])).reshape(intervals, n * m)
    scale = np.abs(windows).max(axis=(1, 2))  # the largest gain entry around each interval
    error = np.abs(predicted - exact).max(axis=1) / np.where(scale > 0, scale, 1.0)
    error[np.arange(intervals) * spacing >= steps] = 0.0  # intervals past the block's end
    smooth = (error <= INTERPOLATION_TOLERANCE).reshape(chunks, NODES_PER_CHUNK).all(axis=1)
    return np.ascontiguousarray(gains), smooth
