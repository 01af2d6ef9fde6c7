"""Linear Gaussian models and their Kalman filter: batch (``run_filter``) and live
(``StreamingFilter``) give the same numbers; :mod:`.fast` is the batch engine (:mod:`.gain_interpolation`,
:mod:`.products` its parts), :mod:`.gaps` its counterpart for blocks with missing rows or NaN cells.

The public contracts ``LinearGaussianModel``, ``run_filter`` and ``StreamingFilter`` are re-exported.
"""

from vgyro_gui.core.kalman.filter import (
    SEGMENT,
    FilterResult,
    LinearGaussianModel,
    StreamingFilter,
    run_filter,
)

__all__ = ["SEGMENT", "FilterResult", "LinearGaussianModel", "StreamingFilter", "run_filter"]
