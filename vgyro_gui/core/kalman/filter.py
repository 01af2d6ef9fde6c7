"""Linear Gaussian state-space models and their Kalman filter: batch (:func:`run_filter`) and live
(:class:`StreamingFilter`).

Model (the paper's Eq. 9-10 and 22-23)::

    x_k = F x_{k-1} + G w_{k-1},   w ~ N(0, Q)      (state noise covariance G Q G^T, the paper's Gamma W)
    z_k = H x_k + v_k,             v ~ N(0, R)

Step convention (the contract): ``x0``, ``P0`` describe the state before the first sample; each step
predicts with F and G Q G^T, then updates with ``Z[k]``, as filterpy's ``predict()`` then ``update()``
do. A library that treats its initial state as the prior of ``Z[0]`` must be started from ``F x0`` and
``F P0 F^T + G Q G^T``. The update uses the Joseph form, and covariances are kept symmetric, so they stay
positive semi-definite over long runs (tested over 10^7 steps).

The batch engine lives in :mod:`vgyro_gui.core.kalman.fast`; it gives the same numbers as a textbook
step-by-step filter (to 1e-9 of each state's standard deviation, tested; measured a few 1e-11), with
O(sqrt N) numpy calls instead of O(N) for the covariances and gains and one compiled loop for the states
(:mod:`vgyro_gui.core.kalman.kernels`), runs the converged part of a record with the constant gain, and
interpolates a slowly changing gain between exact checkpoints where that is verified to the engine's
tolerance.
The filtered variances of every step (:attr:`FilterResult.P_diag`) are computed on first access only.

Missing measurements (NaN): a row with NaN in every column is a sample the filter only predicts over;
a row with some NaN updates with the measurements present (the rows of H and R that remain). The state
after such a step is still the filter's estimate (a prediction where nothing was measured): whether to
show it is the caller's choice. A block without NaN runs through the fast engine; a block with NaN
through its gap engine (:mod:`vgyro_gui.core.kalman.gaps`), which carries the covariance exactly across
the gaps without stepping row by row. :func:`_exact_step` is the rule both follow, one row at a time
(the smoother's reference).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from vgyro_gui.core.kalman.fast import BlockResult, FilterEngine
from vgyro_gui.core.kalman.gaps import GapEngine
from vgyro_gui.core.kalman.model import LinearGaussianModel
from vgyro_gui.core.progress import ProgressCallback, report

#: Samples per call of the batch engine: bounds memory (about 0.5 kB per sample for 6 states) and sets
#: the progress steps.
SEGMENT = 65_536
#: a block whose last this many samples (or more) ran with the converged gain passes it on to the next
#: blocks of a :class:`StreamingFilter` (the gain agreed with it at every checkpoint over that span)
LATCH_STEPS = 4096
#: ... and so does a block that ends, LATCH_STEPS or more samples after the start or the last gap, with a
#: gain within this (relative to the largest entry) of the converged gain found by doubling: on slow
#: filters the exact gain creeps towards it over millions of samples, and its rounding then keeps it
#: outside the engine's GAIN_TOLERANCE. Live blocks (10-50 samples) never hold LATCH_STEPS of their own,
#: so this rule counts the samples of the blocks since the start or the gap: without it a live filter at
#: 1 kHz ran every block through the exact engine for the whole hour (28-37 % of a core a filter for 24
#: gyros in 10-sample blocks, 1.5-2 % with the converged gain).
LATCH_TOLERANCE = 1e-10


@dataclass(frozen=True, eq=False)
class FilterResult:
    """A filtered record.

    Attributes
    ----------
    x : (N, n) ndarray
        Filtered states, ``x[k]`` after the update with ``Z[k]`` (units of the states).
    P : (n, n) ndarray
        Filtered covariance after the last sample.
    innovations : (N, m) ndarray
        ``Z[k] - H F x[k-1]``, the measurement minus its prediction (NaN where not measured). Computed
        on first access (a virtual gyroscope's output needs only ``x``).
    P_diag : (N, n) ndarray
        Filtered variance of each state after each sample (the diagonal of the covariance), in the
        states' units squared. Computed on first access (the exact covariance recursion over every
        sample, which the filter itself skips once the gain has converged).
    variances : callable
        Returns ``P_diag``; called once, on the first access to it.
    residuals : callable
        Returns ``innovations``; called once, on the first access to it.
    twin_x : (N, n) ndarray or None
        The states of a twin record filtered beside (:meth:`StreamingFilter.update_full`), if one was.
    """

    x: np.ndarray
    P: np.ndarray
    residuals: Callable[[], np.ndarray] = field(repr=False)
    variances: Callable[[], np.ndarray] = field(repr=False)
    twin_x: np.ndarray | None = field(default=None, repr=False)

    @cached_property
    def innovations(self) -> np.ndarray:
        """The measurements minus their predictions (N, m); see the class docstring."""
        return self.residuals()

    @cached_property
    def P_diag(self) -> np.ndarray:  # noqa: N802 - the contract's name
        """Filtered variance of each state after each sample (N, n); see the class docstring."""
        return self.variances()


def _as_samples(model: LinearGaussianModel, Z: np.ndarray) -> np.ndarray:
    samples = np.asarray(Z, dtype=float)
    if samples.ndim == 1 and model.n_obs == 1:
        samples = samples[:, None]
    if samples.ndim != 2 or samples.shape[1] != model.n_obs:
        raise ValueError(f"Z must have shape (N, {model.n_obs}), got {samples.shape}")
    if np.any(np.isinf(samples)):
        raise ValueError("Z contains infinite values")
    return samples


def _exact_step(
    model: LinearGaussianModel, x: np.ndarray, P: np.ndarray, z: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One predict + update with the measurements of ``z`` that are not NaN (none: predict only).

    Returns the filtered state, its covariance (Joseph form, symmetrised) and the innovation (NaN where
    ``z`` is NaN)."""
    F = model.F
    x_pred = F @ x
    X = F @ P @ F.T + model.state_noise
    X = 0.5 * (X + X.T)
    present = np.isfinite(z)
    innovation = np.full(z.shape, np.nan)
    if not present.any():
        return x_pred, X, innovation
    H, R = model.H[present], model.R[np.ix_(present, present)]
    nu = z[present] - H @ x_pred
    S = H @ X @ H.T + R
    K = np.linalg.solve(S, H @ X).T
    A = np.eye(model.n_states) - K @ H
    P_new = A @ X @ A.T + K @ R @ K.T
    innovation[present] = nu
    return x_pred + K @ nu, 0.5 * (P_new + P_new.T), innovation


def _constant(value: np.ndarray) -> Callable[[], np.ndarray]:
    """A callable that returns ``value`` (the lazily computed fields of a :class:`FilterResult`)."""
    return lambda: value


def _runs(complete: np.ndarray) -> list[tuple[int, int, bool]]:
    """(start, stop, complete) of the maximal runs of equal values in the boolean array ``complete``."""
    edges = np.flatnonzero(np.diff(complete.astype(np.int8))) + 1
    bounds = np.r_[0, edges, complete.size]
    return [(int(a), int(b), bool(complete[a])) for a, b in zip(bounds[:-1], bounds[1:])]


class StreamingFilter:
    """The Kalman filter for live data: feed blocks as they arrive.

    ``update`` on consecutive blocks gives the same states as :func:`run_filter` on their concatenation,
    however the stream is split (to 1e-10 of each state's standard deviation, tested). Once a block has
    reached the converged gain, the blocks after it run with that gain (until a gap): over long records
    the exact covariance's rounding grows with its unobservable part, and its gain would otherwise wobble
    around the converged one by more than the engine's tolerance and send every block down the slow
    time-varying path.

    A *twin* record (e.g. the same gyros plus a known rate) can be filtered beside the stream from its
    first block on, with NaN in the same cells: its states come from the same gains (which depend on
    the model and the missing cells only), so they cost the state recursion alone and are those a
    filter of its own would give (to the engine's rounding). Once a block comes without it, the twin
    has ended.

    Parameters
    ----------
    model : LinearGaussianModel
        The model; filtering starts from its ``x0``, ``P0`` (the twin's too).
    interpolate : bool
        ``False``: no interpolated gains, the per-step Riccati recursion wherever the gain has not
        converged (the exact reference of the tests and benchmarks; see :class:`FilterEngine`).
    """

    def __init__(self, model: LinearGaussianModel, interpolate: bool = True) -> None:
        self.model = model
        self._engine = FilterEngine(model, interpolate)
        self._gaps = GapEngine(self._engine)
        self._x = model.x0.copy()
        self._P = model.P0.copy()
        self._samples = 0
        self._gain: np.ndarray | None = None  # the converged gain, once a block has reached it
        self._since_gap = 0  # samples since the start or the last block with a gap
        self._converged: np.ndarray | None = None  # the converged gain by doubling, when first needed
        self._twin_x: np.ndarray | None = model.x0.copy()  # the twin's state; None once it has ended

    @property
    def x(self) -> np.ndarray:
        """The current filtered state (n,), a copy."""
        return self._x.copy()

    @property
    def P(self) -> np.ndarray:
        """The current filtered covariance (n, n), a copy."""
        return self._P.copy()

    @property
    def samples(self) -> int:
        """Number of samples filtered so far."""
        return self._samples

    @property
    def on_converged_gain(self) -> bool:
        """Whether the blocks now run with the converged gain (until a gap): the cheap path."""
        return self._gain is not None

    def update_full(self, block: np.ndarray, twin: np.ndarray | None = None) -> FilterResult:
        """Filter a block (k x m, k may be 0; NaN = not measured, see the module docstring) and return
        states, innovations and variances; with ``twin`` (k x m, NaN in the same cells) the twin
        record's states too (``twin_x``, see the class docstring)."""
        samples = _as_samples(self.model, block)
        n, m = self.model.n_states, self.model.n_obs
        if samples.shape[0] == 0:
            return _empty_result(self.P, n, m)
        Z, x_start = samples, self._x
        if twin is not None:
            Z, x_start = self._with_twin(samples, twin)
        else:
            self._twin_x = None
        if np.isnan(samples).any():
            return self._update_with_gaps(Z, x_start)
        return self._update_complete(Z, x_start)

    def _with_twin(self, samples: np.ndarray, twin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The block and its twin as a stack of two records (k, 2, m), and their states (2, n)."""
        paired = _as_samples(self.model, twin)
        if self._twin_x is None:
            raise ValueError("the twin record has ended: it must come with every block from the first")
        if paired.shape != samples.shape or not np.array_equal(np.isnan(paired), np.isnan(samples)):
            raise ValueError("a twin record must have the block's shape and NaN in the same cells")
        return np.stack([samples, paired], axis=1), np.stack([self._x, self._twin_x])

    def _update_with_gaps(self, Z: np.ndarray, x_start: np.ndarray) -> FilterResult:
        """A block with NaN, through the gap engine (:mod:`~vgyro_gui.core.kalman.gaps`)."""
        self._gain = None  # a gap moves the covariance away from the converged one
        self._since_gap = 0
        result, starts = self._gaps.block(x_start, self._P, Z)
        samples = Z if Z.ndim == 2 else Z[:, 0]
        return self._advanced(result, samples, lambda: self._gaps.variances(starts, samples))

    def _reached_converged_gain(self, gain: np.ndarray) -> np.ndarray | None:
        """The converged gain (by doubling, computed once) if ``gain`` is within :data:`LATCH_TOLERANCE`
        of it, else ``None``."""
        if self._converged is None:
            try:
                self._converged = self._engine.converged_gain(self.model.P0)
            except ValueError:
                self._converged = np.full_like(gain, np.nan)
        scale = float(np.abs(self._converged).max())
        if float(np.abs(gain - self._converged).max()) <= LATCH_TOLERANCE * scale:
            return self._converged
        return None

    def _update_complete(self, Z: np.ndarray, x_start: np.ndarray) -> FilterResult:
        P_start = self._P
        steps = Z.shape[0]
        if self._gain is not None:
            result = self._engine.steady_block(x_start, P_start, Z, self._gain)
        else:
            result = self._engine.block(x_start, P_start, Z)
            self._since_gap += steps
            if steps - result.exact_steps >= LATCH_STEPS:
                self._gain = result.gain
            elif self._since_gap >= LATCH_STEPS:
                self._gain = self._reached_converged_gain(result.gain)
        samples = Z if Z.ndim == 2 else Z[:, 0]
        return self._advanced(result, samples, lambda: self._engine.variances(P_start, steps))

    def _advanced(
        self, result: BlockResult, samples: np.ndarray, variances: Callable[[], np.ndarray]
    ) -> FilterResult:
        """Move the stream past a filtered block (of ``samples``; ``result.x`` (k, 2, n) with a twin);
        its result, with the block's ``variances``."""
        states, twin_states = result.x, None
        if states.ndim == 3:
            states, twin_states = states[:, 0], states[:, 1]
            self._twin_x = twin_states[-1].copy()
        x_start = self._x
        self._x = states[-1].copy()
        self._P = result.P
        self._samples += samples.shape[0]

        def innovations() -> np.ndarray:
            return self._engine.innovations(x_start, states, samples)

        return FilterResult(states, result.P.copy(), innovations, variances, twin_states)

    def update(self, block: np.ndarray) -> np.ndarray:
        """Filter a block of samples (k x m) and return its filtered states (k x n)."""
        return self.update_full(block).x


def run_filter(
    model: LinearGaussianModel, Z: np.ndarray, progress: ProgressCallback | None = None
) -> FilterResult:
    """Run the Kalman filter over a whole record.

    Parameters
    ----------
    model : LinearGaussianModel
        The model, with its initial state.
    Z : (N, m) array_like
        The measurements, one row per sample (e.g. deg/s for gyro rates).
    progress : callable, optional
        Called with the fraction done; raise :class:`~vgyro_gui.core.progress.Cancelled` from it to stop.

    Returns
    -------
    FilterResult
        Filtered states, final covariance, innovations and filtered variances.
    """
    samples = _as_samples(model, Z)
    stream = StreamingFilter(model)
    total = samples.shape[0]
    parts = []
    report(progress, 0.0)
    for start in range(0, total, SEGMENT):
        parts.append(stream.update_full(samples[start : start + SEGMENT]))
        report(progress, min(total, start + SEGMENT) / total)
    if not parts:
        return _empty_result(model.P0.copy(), model.n_states, model.n_obs)
    return _joined(parts, stream.P)


def _empty_result(P: np.ndarray, n: int, m: int) -> FilterResult:
    return FilterResult(np.empty((0, n)), P, lambda: np.empty((0, m)), lambda: np.empty((0, n)))


def _joined(parts: list[FilterResult], P: np.ndarray) -> FilterResult:
    """The results of consecutive blocks as one (their innovations and variances joined when asked)."""
    return FilterResult(
        x=np.concatenate([p.x for p in parts]),
        P=P,
        residuals=lambda: np.concatenate([p.innovations for p in parts]),
        variances=lambda: np.concatenate([p.P_diag for p in parts]),
    )
