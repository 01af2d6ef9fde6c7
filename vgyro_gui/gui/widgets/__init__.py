"""Reusable plot and table widgets (they draw core results and hold no analysis state)."""

from vgyro_gui.gui.widgets.allan_plot import AllanPlot
from vgyro_gui.gui.widgets.coefficient_table import CoefficientTable

__all__ = ["AllanPlot", "CoefficientTable"]
