"""The Allan tab's rate against temperature: shown when the recording has a temperature channel.

Each gyro's :data:`~vgyro_gui.core.thermal.BLOCKS` block means of its rate (as recorded, before any
compensation) against the block means of the temperature, over the part analysed, with the
analysis' fitted sensitivity (``GyroAnalysis.thermal``, :mod:`vgyro_gui.core.thermal`) as a line
through the means, and its value ± 1-sigma [deg/h/degC] and the block means' correlation r in the
legend under the plot. The panel watches an ``AllanTab``'s ``analysis_ready``; it hides itself for a
recording without a temperature channel.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtWidgets import QGroupBox, QLabel, QVBoxLayout

from vgyro_gui.core.thermal import block_means, temperature_channel
from vgyro_gui.gui.widgets.palette import gyro_colours
from vgyro_gui.workspace.selection import select_range

#: the plot's height, px (the side panel is narrow)
PLOT_HEIGHT = 200
_HOUR = 3600.0


def thermal_points(recording, request, analysis) -> list[tuple[str, np.ndarray, np.ndarray, object]]:
    """``(gyro, temperature block means [degC], rate block means [deg/h], ThermalFit)`` of each gyro
    with a thermal fit, over the part of ``recording`` the ``request`` analysed; empty without a
    temperature channel."""
    channel = temperature_channel(recording)
    if channel is None:
        return []
    part = select_range(recording, request.t_start, request.t_stop, request.rate_hz)
    temp = block_means(np.asarray(part.aux[channel], dtype=float))
    points = []
    for i, g in enumerate(analysis.gyros):
        if g.thermal is None or i >= part.gyros.shape[1]:
            continue
        rate = block_means(np.asarray(part.gyros[:, i], dtype=float)) * _HOUR
        ok = np.isfinite(temp) & np.isfinite(rate)
        points.append((g.name, temp[ok], rate[ok], g.thermal))
    return points


def legend_line(name: str, fit) -> str:
    """``"gyro1: 12.3 ± 0.41 deg/h/°C (r = 0.98)"`` for a gyro's thermal fit."""
    s = fit.sensitivity
    if s.value is None:
        return f"{name}: no sensitivity (the temperature does not change)"
    sigma = "" if s.sigma is None else f" ± {s.sigma:.2g}"
    follows = "" if fit.follows else ", not significant"
    return f"{name}: {s.value:.3g}{sigma} deg/h/°C (r = {fit.correlation:.2f}{follows})"


class ThermalPanel(QGroupBox):
    """Rate against temperature for an ``AllanTab`` (see the module docstring)."""

    def __init__(self, tab) -> None:
        super().__init__("Rate against temperature")
        self.tab = tab
        self.plot = pg.PlotWidget(background="w")
        self.plot.setFixedHeight(PLOT_HEIGHT)
        self.plot.setMouseEnabled(x=False, y=False)
        self.plot.hideButtons()
        self.plot.showGrid(x=True, y=True, alpha=0.2)
        self.plot.setLabel("bottom", "temperature [°C]")
        self.plot.setLabel("left", "rate [deg/h]")
        for name in ("left", "bottom"):
            self.plot.getAxis(name).setTextPen("#222222")
            self.plot.getAxis(name).setPen("#333333")
            self.plot.getAxis(name).enableAutoSIPrefix(False)
        self.legend = QLabel("")
        self.legend.setWordWrap(True)
        self.legend.setStyleSheet("font-size: 11px;")
        self.legend.setToolTip(
            "Each gyro's block means (dots) and its least-squares slope on temperature (line), ± 1σ\n"
            "from the block means' scatter; the rate as recorded, before any compensation"
        )
        box = QVBoxLayout(self)
        box.addWidget(self.plot)
        box.addWidget(self.legend)
        self.setVisible(False)
        tab.analysis_ready.connect(self.show_analysis)

    def show_analysis(self, analysis) -> None:
        """Draw ``analysis`` of the tab's recording (hidden when it has no temperature channel, or
        while the tab shows its accelerometers)."""
        self.plot.clear()
        recording = self.tab.recording
        gyros_shown = recording is not None and not self.tab.showing_accelerometers()  # a gyro's panel
        points = thermal_points(recording, self.tab.controls.request(), analysis) if gyros_shown else []
        self.setVisible(bool(points))
        if not points:
            self.legend.setText("")
            return
        colours = gyro_colours(len(analysis.gyros))
        names = [g.name for g in analysis.gyros]
        lines = []
        for name, temp, rate, fit in points:
            colour = colours[names.index(name)]
            self.plot.plot(temp, rate, pen=None, symbol="o", symbolSize=5, symbolBrush=colour, symbolPen=None)
            s = fit.sensitivity.value
            if s is not None and temp.size:
                ends = np.array([temp.min(), temp.max()])
                self.plot.plot(ends, rate.mean() + s * (ends - temp.mean()), pen=pg.mkPen(colour, width=2))
            lines.append(f'<span style="color: {colour}">●</span> {legend_line(name, fit)}')
        self.legend.setText("<br>".join(lines))
