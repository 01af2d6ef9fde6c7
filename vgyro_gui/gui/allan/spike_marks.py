"""Marks on the Allan tab's drift plot where the analysis found spikes (``core.spikes``)."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg

#: most spikes marked (the note gives the count; thousands of marks would hide the drift)
MAX_MARKS = 500


class SpikeMarks:
    """Red crosses on ``plot``'s drift curves at each spike's time, in the plot's unit."""

    def __init__(self, plot: pg.PlotWidget) -> None:
        self.item = pg.ScatterPlotItem(
            symbol="x", size=9, pen=pg.mkPen("#d62728", width=2), brush=pg.mkBrush("#d62728")
        )
        self.item.setZValue(20)
        plot.addItem(self.item)
        self._points = (np.zeros(0), np.zeros(0))
        self._scale = 1.0

    @property
    def count(self) -> int:
        """Number of marks drawn."""
        return int(self._points[0].size)

    def show(self, quality, drift: tuple[np.ndarray, np.ndarray] | None) -> None:
        """Mark the spikes of a ``DataQuality`` (None or no spikes: clear the marks) on the drift
        curves ``drift = (t [s], block means (k, n) [deg/s])``, at each spike's time on its gyro's
        curve (the recorded value may be far off the curves' scale; the note gives it)."""
        if quality is None or quality.spike_t is None or not quality.spike_count or drift is None:
            self._points = (np.zeros(0), np.zeros(0))
        else:
            biggest = np.argsort(-np.abs(quality.spikes.deviations))[:MAX_MARKS]
            times, gyros = quality.spike_t[biggest], quality.spikes.gyros[biggest]
            t, means = drift
            level = np.array([np.interp(ti, t, means[:, g]) for ti, g in zip(times, gyros)])
            self._points = (times, level)
        self._draw()

    def set_scale(self, scale: float) -> None:
        """The display unit's factor from deg/s."""
        self._scale = scale
        self._draw()

    def _draw(self) -> None:
        t, values = self._points
        self.item.setData(t, values * self._scale)
