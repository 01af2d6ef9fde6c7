"""Linear Gaussian models and their Kalman filter: batch (``run_filter``) and live
(``StreamingFilter``) give the same numbers; :mod:`.fast` is the batch engine (:mod:`.gain_interpolation`,
:mod:`.products` its parts), :mod:`.gaps` its counterpart for blocks with missing rows or NaN cells;
:mod:`.kernels` holds their per-step loops compiled with numba (imported by the first filter only).

The public contracts ``LinearGaussianModel``, ``run_filter`` and ``StreamingFilter`` are re-exported.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.kalman: FilterResult(x, P, residuals, variances); .innovations and .P_diag computed when asked
core.kalman: StreamingFilter/run_filter take NaN (row: predict only; cell: update with the rest);
#   a StreamingFilter keeps the converged gain once a block reached it (until a gap)
StreamingFilter.update_full(block, twin=None) -> FilterResult (.twin_x: a twin record's states, NaN in the
#   same cells, from the first block on, with the block's gains); FilterEngine/GapEngine.block take a
#   stack of records Z (N, r, m) from states (r, n)
core.kalman.fast: where the gain has not converged, each chunk's per-step gains are interpolated
#   (quartic through 5 exact checkpoint gains from the chunk's own start) if they agree with exact gains
#   at the 4 interval midpoints to INTERPOLATION_TOLERANCE (GAIN_TOLERANCE / 2); else the per-step
#   Riccati recursion. FilterEngine(model, interpolate=False) / StreamingFilter(model, interpolate=False):
#   the per-step recursion everywhere (the reference of tests and bench_kalman.py); a chunk that fails
#   the check is cut in halves down to 8 steps (gain_interpolation.refined_gains) before the recursion;
#   BlockResult.riccati_steps counts the samples that ran it
FilterEngine(model).converged_gain(P) -> K; response.converged_gain(model), common_input_response(model,
    freqs_hz, rate_hz, state=-1) -> complex, filter_bandwidth_hz(model, rate_hz, state=-1) -> Hz
smoother.rts_smooth(model, Z, states=None, progress=None) -> (N, k)   # RTS, = filterpy's rts_smoother
core.kalman.kernels: filter_states, steady_states, linear_recursion, riccati_apply, scatter_gains (numba,
#   nogil, cache=True; compiled once per process on first use; numba is not imported before)
"""

from vgyro_gui.core.kalman.filter import (
    SEGMENT,
    FilterResult,
    LinearGaussianModel,
    StreamingFilter,
    run_filter,
)

__all__ = ["SEGMENT", "FilterResult", "LinearGaussianModel", "StreamingFilter", "run_filter"]
