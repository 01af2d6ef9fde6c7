"""The temperature channel on the Allan tab's drift plot: its block means in °C on a right axis of
their own, a dashed grey line under the rates, so that a drift that follows temperature shows at a
glance (the rate against temperature itself is :mod:`vgyro_gui.gui.allan.thermal_panel`'s).

The curve lives in a second view box sharing the drift plot's time axis (pyqtgraph's multiple-axes
pattern); without a temperature channel (``core.thermal.temperature_channel``) the right axis and
the curve are hidden.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt

from vgyro_gui.core.thermal import temperature_channel

#: the temperature curve's pen: dashed grey, beneath the gyros' colours
TEMPERATURE_PEN = pg.mkPen("#777777", width=1.5, style=Qt.DashLine)


class DriftTemperature:
    """A temperature curve on ``drift`` (a ``pg.PlotWidget`` with time on its bottom axis)."""

    def __init__(self, drift: pg.PlotWidget) -> None:
        self.item = drift.getPlotItem()
        self.view = pg.ViewBox(enableMouse=False)
        self.item.scene().addItem(self.view)
        self.item.getAxis("right").linkToView(self.view)
        self.view.setXLink(self.item)
        self.item.vb.sigResized.connect(self._follow)
        self.curve = pg.PlotDataItem(pen=TEMPERATURE_PEN)
        self.view.addItem(self.curve)
        self.channel: str | None = None
        self.show(None, None)

    def show(self, recording, preview) -> None:
        """Draw ``recording``'s temperature channel through ``preview(t, values) -> (t, means)`` (the
        drift plot's block means), or hide the axis and the curve (no recording, no channel)."""
        self.channel = None if recording is None else temperature_channel(recording)
        visible = self.channel is not None
        self.item.showAxis("right", visible)
        self.curve.setVisible(visible)
        if not visible:
            self.curve.setData([], [])
            return
        values = np.asarray(recording.aux[self.channel], dtype=float)
        t, means = preview(recording.t, values[:, None])
        self.curve.setData(t, means[:, 0])
        axis = self.item.getAxis("right")
        axis.setLabel(f"{self.channel} [°C]")
        axis.setTextPen("#555555")
        axis.enableAutoSIPrefix(False)
        self.view.enableAutoRange(axis=pg.ViewBox.YAxis)
        self._follow()

    def _follow(self) -> None:
        """Keep the temperature's view box on the drift plot's (after every resize)."""
        self.view.setGeometry(self.item.vb.sceneBoundingRect())
        self.view.linkedViewChanged(self.item.vb, self.view.XAxis)
