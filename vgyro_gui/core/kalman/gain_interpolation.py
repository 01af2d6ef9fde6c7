"""Per-step Kalman gains of a slowly varying filter, interpolated between exact checkpoint gains and
verified at further exact checkpoints, instead of the per-step Riccati recursion.

Where the gain has not converged but changes slowly (the paper's ARMA model: an AR root 1.8e-6 inside
the unit circle, a time constant of ~5e5 samples; the Gauss-Markov comparison model likewise), the gain
is a smooth function of the step index: a sum of slowly decaying modes. The engine has the exact
predicted covariance at every chunk start (:meth:`FilterEngine.chunk_starts`), and the doubling maps
carry it, batched over the chunks, 2^j steps further. So, for each chunk of L steps:

1. Nodes: the exact gains at the offsets 0, h, 2h, 3h, 4h = L (h = L / 4), each from the chunk's own
   start (as the per-step recursion also starts from it, so both carry the same rounding of it).
2. Every step's gain from the quartic through the five nodes (one (L, 5) weight matrix for all chunks).
3. The check: the exact gain at the midpoint of each of the four intervals against the interpolated
   one. A chunk keeps its interpolated gains only if they agree at all four to
   :data:`INTERPOLATION_TOLERANCE`, with the margin below.
4. A chunk that fails is cut in two halves, each started from its exact covariance and interpolated and
   checked in the same way (:func:`refined_gains`; the error of the quartic falls with the fifth power
   of the node spacing, 32x per halving), down to chunks of 2^MIN_LOG2_LENGTH steps; only the chunks
   that fail at that length run the exact per-step recursion (:meth:`FilterEngine.riccati_pass`).
   Measured on the 7-state comparison filter with 1 % of the rows missing (1 h at 100 Hz): 58 % of the
   64-step pieces failed (a Gauss-Markov gain mode of ~500 steps, stirred by every gap), and the
   per-step recursion ran 210,168 of 360,000 steps; cut in halves, 7,689 (the 4-step heads after each
   gap), and that filter's CPU time fell from 1.02 s to 0.70 s.

Why the midpoints bound the whole interval: the error of the quartic is
``w(t) h^5 K^(5)(xi) / 120`` with ``w(t) = t (t - 1) (t - 2) (t - 3) (t - 4)`` (t = offset / h), and in
each interval the largest ``|w|`` is within :data:`MIDPOINT_MARGIN` of its value at the midpoint (1.107
in the outer intervals, 1.009 in the inner ones), so where K^(5) changes little within h steps the
midpoint error times the margin bounds the interval. A gain mode fast enough to change K^(5) within h
steps (time constant ~h) makes the midpoint error of that mode larger than the mode itself (|w| > 1),
so it passes only once it has decayed below the tolerance. The quantity checked is the
difference from the exact gain relative to the largest entry of the chunk's node gains.

The tolerance is half the engine's GAIN_TOLERANCE (the bound it already accepts for replacing gains by
the converged one), so an interpolated chunk is held closer to the exact gains than a time-invariant
tail is. What that means for the states, measured (tests/core/test_kalman_interpolation.py asserts
bounds on the first and third, tests/benchmarks/bench_kalman.py prints the second on 2.9e6 samples):

- streaming equals batch on a slow VG2-like model to 4.8e-11 of each state's standard deviation
  (1.1e-11 with the per-step path everywhere); filterpy to 1e-9 (tested);
- the states differ from the per-step path by 9.6e-11 of each state's standard deviation over 2.9e6
  samples of that model, and by 2.2e-10 on the 8 h VG2 filter, whose per-step path itself changes by
  1.4e-9 when its blocks are cut elsewhere (rounding of a covariance that grows without bound);
- against an extended-precision (80-bit) filter: 4.0e-11 on 20,000 samples of the slow model (the
  per-step path 2.3e-11, filterpy 1.6e-11); on 300,000 samples of the 8 h VG2 model: 4.2e-9 with
  interpolated gains, 4.1e-9 for the per-step engine, 2.3e-9 for filterpy (the 7-state comparison
  model: 7.4e-9, 7.3e-9, 2.2e-9). The engine's own rounding dominates, not the interpolation.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from vgyro_gui.core.kalman.products import times

#: nodes per chunk: offsets 0, 1, 2, 3, 4 times L / 4
NODES = 5
#: largest difference between an interpolated and the exact gain anywhere in a chunk, relative to the
#: largest entry of its node gains: half the engine's :data:`~vgyro_gui.core.kalman.fast.GAIN_TOLERANCE`
INTERPOLATION_TOLERANCE = 1e-11
#: largest |w| of an interval over |w| at its midpoint (outer intervals; the module docstring)
MIDPOINT_MARGIN = 1.11
#: shortest chunk (log2 of steps) interpolated: the node spacing must leave a midpoint (h >= 2)
MIN_LOG2_LENGTH = 3


class CovarianceMap(Protocol):
    """A map of predicted covariances over a number of steps (``fast.RiccatiMap``)."""

    def apply(self, X: np.ndarray) -> np.ndarray:
        """The stack of covariances ``X`` (k, n, n) carried over the map's steps."""
        ...


class GainEngine(Protocol):
    """What :func:`interpolated_gains` and :func:`refined_gains` need of the batch engine
    (``fast.FilterEngine``, which imports this module: a protocol, not that class, so that neither
    module imports the other)."""

    def doubling_map(self, j: int) -> CovarianceMap:
        """The map over 2^j steps."""
        ...

    def gains(self, X: np.ndarray) -> np.ndarray:
        """The Kalman gains of the predicted covariances ``X`` (k, n, n)."""
        ...

    def riccati_pass(self, starts: np.ndarray, length: int) -> tuple[np.ndarray, np.ndarray | None]:
        """Gains (L, C, n, m) of ``length`` steps of the per-step recursion from each of ``starts``."""
        ...


def lagrange_weights(offsets: np.ndarray) -> np.ndarray:
    """Weights (len(offsets), 5) of the quartic through nodes at 0 .. 4, evaluated at ``offsets``."""
    weights = np.ones((offsets.size, NODES))
    for q in range(NODES):
        for r in range(NODES):
            if r != q:
                weights[:, q] *= (offsets - r) / (q - r)
    return weights


def interpolated_gains(engine: GainEngine, starts: np.ndarray, half: np.ndarray, log2_length: int):
    """Interpolated gains of chunks of L = 2^log2_length steps, and which chunks passed the check (see
    the module docstring).

    Parameters
    ----------
    engine : GainEngine
        The filter (its doubling maps and gains).
    starts, half : (C, n, n) ndarray
        Predicted covariances at the chunk starts and L / 2 steps on.
    log2_length : int
        log2 of the chunk length L, at least :data:`MIN_LOG2_LENGTH`.

    Returns
    -------
    gains : (L, C, n, m) ndarray
        Interpolated gains, step-major ([i, c] is step c L + i), as :meth:`FilterEngine.riccati_pass`.
    smooth : (C,) bool ndarray
        The chunks that passed the check.
    """
    chunks, n = starts.shape[:2]
    length = 1 << log2_length
    quarter, whole = engine.doubling_map(log2_length - 2), engine.doubling_map(log2_length)
    nodes = np.stack([starts, quarter.apply(starts), half, quarter.apply(half), whole.apply(starts)])
    node_gains = engine.gains(nodes.reshape(-1, n, n)).reshape(NODES, -1)  # (5, C n m)
    gains = times(lagrange_weights(np.arange(length) / (length >> 2)), node_gains)
    midpoints = engine.doubling_map(log2_length - 3).apply(nodes[:4].reshape(-1, n, n))
    exact = engine.gains(midpoints).reshape(4, chunks, -1)
    predicted = times(lagrange_weights(np.arange(4) + 0.5), node_gains).reshape(4, chunks, -1)
    scale = np.abs(node_gains.reshape(NODES, chunks, -1)).max(axis=(0, 2))
    error = MIDPOINT_MARGIN * np.abs(predicted - exact).max(axis=(0, 2))
    smooth = error <= INTERPOLATION_TOLERANCE * scale
    return gains.reshape(length, chunks, n, -1), smooth


class RefinedGains(NamedTuple):
    """What :func:`refined_gains` gives: the gains (L, C, n, m, step-major, as
    :meth:`FilterEngine.riccati_pass`), how many of the C L steps have gains from the per-step
    recursion, and the share of the C chunks that passed the check at their full length."""

    gains: np.ndarray
    riccati_steps: int
    passed: float


def refined_gains(engine: GainEngine, starts: np.ndarray, half: np.ndarray, log2_length: int) -> RefinedGains:
    """Gains of chunks of L = 2^log2_length steps: interpolated where they pass the check, the chunks
    that fail cut in halves and tried again, down to 2^MIN_LOG2_LENGTH steps, the per-step recursion
    for what fails there (step 4 of the module docstring).

    Parameters
    ----------
    engine, starts, half, log2_length
        As for :func:`interpolated_gains` (``log2_length`` at least :data:`MIN_LOG2_LENGTH`).
    """
    length = 1 << log2_length
    gains, smooth = interpolated_gains(engine, starts, half, log2_length)
    passed = float(smooth.mean())
    rough = np.flatnonzero(~smooth)
    if rough.size == 0:
        return RefinedGains(gains, 0, passed)
    if log2_length == MIN_LOG2_LENGTH:
        gains[:, rough] = engine.riccati_pass(starts[rough], length)[0]
        return RefinedGains(gains, int(rough.size) * length, passed)
    halves = np.concatenate([starts[rough], half[rough]])  # the first halves, then the second ones
    quarters = engine.doubling_map(log2_length - 2).apply(halves)
    refined = refined_gains(engine, halves, quarters, log2_length - 1)
    gains[: length >> 1, rough] = refined.gains[:, : rough.size]
    gains[length >> 1 :, rough] = refined.gains[:, rough.size :]
    return RefinedGains(gains, refined.riccati_steps, passed)
