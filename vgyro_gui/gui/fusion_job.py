"""What the Fusion tab's widgets read of a run: the core's :class:`FusionResult` under the tab's names.

The run itself is :func:`~vgyro_gui.core.fusion_pipeline.fuse` (edited terms and correlation, ARMA
order by AIC/BIC, partial outputs through ``on_partial``): the tab calls it in a worker. This module
only keeps the names the plots, the results panel and the report read (``run.result``, ``run.trace``,
``run.correlation_edited``...). No Qt here.
"""

from __future__ import annotations

from dataclasses import dataclass

from vgyro_gui.core.fusion_dynamic import DynamicTrace
from vgyro_gui.core.fusion_pipeline import FusionResult, PartialFusion

__all__ = ["PartialFusion", "TabFusion"]


@dataclass(frozen=True, eq=False)
class TabFusion:
    """A finished run of the Fusion tab: the core's result, read through the tab's names."""

    result: FusionResult

    @property
    def arma_selection(self) -> str:
        """The ARMA order choice: "fixed", "aic" or "bic" (``FusionResult.arma_selection``)."""
        return self.result.arma_selection

    @property
    def arma_scores(self) -> dict[tuple[int, int], float]:
        """AIC/BIC of each (p, q) tried by automatic selection; empty when the order was fixed."""
        return self.result.arma_scores

    @property
    def correlation_edited(self) -> bool:
        """Whether rho was given (edited by the user) rather than computed from the data."""
        return self.result.correlation_given

    @property
    def trace(self) -> DynamicTrace | None:
        """The dynamic plot's data (the dynamic check's first turntable cycle), ``None`` without it."""
        return None if self.result.dynamic is None else self.result.dynamic.trace
