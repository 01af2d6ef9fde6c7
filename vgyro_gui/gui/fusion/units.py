"""The Fusion tab's display unit: the "Units" combo, and what the plots show in it.

The run's numbers stay in deg/s (the ``FusionResult``, the workspace, the exports); only what is
shown is scaled, by :func:`~vgyro_gui.core.display_units.rate_scale`, so a switch needs no new run and a
switch back shows exactly the numbers before. :class:`ShownRates` keeps each curve's deg/s data and
each axis label's template, and redraws them all when the unit changes. The choice is kept in
QSettings (:data:`UNITS_KEY`), like the other remembered UI choices; the default is deg/s.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QComboBox

from vgyro_gui.core.display_units import DISPLAY_UNITS, RATE_SCALE, rate_scale

#: QSettings key of the Fusion tab's display unit
UNITS_KEY = "fusion/display_units"
DEFAULT_UNITS = "deg/s"
AXIS_COLOR = "#303030"  # as plots.AXIS_COLOR
UNITS_TIP = (
    "Unit of the rates shown in the Fusion plots and results tables (deg/s, deg/h, rad/s); with rad/s the\n"
    "ARW and BI levels show in SI too. The run is kept in deg/s: switching redraws, it does not run again.\n"
    "The noise-terms table and the ω step keep their units; the exports (report, JSON, CSV) are in deg/s."
)


def units_combo() -> QComboBox:
    """The combo of :data:`~vgyro_gui.core.display_units.DISPLAY_UNITS`, showing the remembered choice."""
    combo = QComboBox()
    combo.addItems(list(DISPLAY_UNITS))
    combo.setToolTip(UNITS_TIP)
    combo.setCurrentText(remembered_units())
    return combo


def remembered_units() -> str:
    """The unit kept in QSettings, or deg/s when there is none or it is unknown."""
    value = str(QSettings().value(UNITS_KEY, DEFAULT_UNITS))
    return value if value in RATE_SCALE else DEFAULT_UNITS


def remember_units(units: str) -> None:
    """Keep ``units`` in QSettings for the next start."""
    QSettings().setValue(UNITS_KEY, units)


class ShownRates:
    """Curves whose y data are rates [deg/s] and axis labels naming the unit, shown in ``units``.

    :meth:`set_data` draws a curve (and keeps its deg/s data), :meth:`label` sets a label from a
    template with ``{unit}``; :meth:`set_units` redraws both in another unit.
    """

    def __init__(self, units: str = DEFAULT_UNITS) -> None:
        self.units = units
        self.scale = rate_scale(units)
        self._curves: dict[int, tuple[pg.PlotDataItem, object, object]] = {}
        self._labels: dict[tuple[int, str], tuple[pg.PlotItem, str, str]] = {}

    def scaled(self, y):
        """``y`` [deg/s] in the display unit (``y`` itself for deg/s)."""
        return y if self.scale == 1.0 or y is None else np.asarray(y, dtype=float) * self.scale

    def set_data(self, item: pg.PlotDataItem, x, y) -> None:
        """Draw ``item`` with ``x`` and ``y`` [deg/s] shown in the display unit."""
        self._curves[id(item)] = (item, x, y)
        item.setData(x, self.scaled(y))

    def label(self, plot: pg.PlotItem, side: str, template: str) -> None:
        """Set ``plot``'s ``side`` axis label to ``template`` with ``{unit}`` the display unit."""
        self._labels[(id(plot), side)] = (plot, side, template)
        plot.setLabel(side, template.format(unit=self.units), color=AXIS_COLOR)

    def forget(self, items) -> None:
        """Drop the curves and the plots' labels of ``items`` (about to be deleted)."""
        gone = {id(item) for item in items}
        self._curves = {k: v for k, v in self._curves.items() if k not in gone}
        self._labels = {k: v for k, v in self._labels.items() if k[0] not in gone}

    def set_units(self, units: str) -> None:
        """Redraw every curve and label in ``units``."""
        self.units, self.scale = units, rate_scale(units)
        for item, x, y in self._curves.values():
            item.setData(x, self.scaled(y))
        for plot, side, template in self._labels.values():
            plot.setLabel(side, template.format(unit=units), color=AXIS_COLOR)
