"""Allan deviation: the overlapping estimate on Stable32's tau grids (:mod:`.deviation`), noise
identification (:mod:`.noise_id`), EDF and chi-square bounds (:mod:`.confidence`), and the
covariance between AVAR estimates at different taus used by the noise fit (:mod:`.covariance`).

The public contract ``vgyro_gui.core.allan.allan_deviation`` is re-exported here.
"""

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation, tau_grid

__all__ = ["AllanResult", "allan_deviation", "tau_grid"]
