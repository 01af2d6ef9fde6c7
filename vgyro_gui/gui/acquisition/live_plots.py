"""Live plots of the chosen gyros (or other channels: accelerometers, temperatures, each kind in its
units, :meth:`LivePlots.set_channels`): one plot per channel up to four, overlaid four plots beyond.

x in seconds. Each redraw hands the curves only the frames in view, peak-decimated (min and max
per bin of one pixel, two when overlaid; :func:`.curve_bundle.peak_decimate`, all gyros at once,
the complete bins kept from one redraw to the next by :class:`.peak_cache.PeakCache`) when there
are more frames than bins, so the cost per redraw follows the plot's width, not the
frames held or the window shown; each plot's curves are one
:class:`~vgyro_gui.gui.acquisition.curve_bundle.CurveBundle`, and a redraw is one paint. The
plots follow the newest data (the last ``window_s`` seconds, the right edge on the bins' grid so
that a redraw scrolls the curves' image by whole pixels, :mod:`.curve_image`; during the first
window after the start or a clear, the axis stays on ``window_s`` seconds from the first frame and
fills from the left, so that it does not stretch at every redraw) until the operator zooms or pans
with the mouse; then they stay where they were put while the data keeps coming, and
:meth:`LivePlots.follow` (the "Follow live" button) brings them back. Freezing stops the redraws
only: acquisition and recording go on, and the view catches up when unfrozen. Which gyros are
drawn is :meth:`LivePlots.set_selected` (the channel picker); the work per redraw grows with the
gyros drawn, not with those the device sends. The curves break at gaps (frames missing: a step
longer than 1.5 frame intervals, or bins when reduced; :func:`.curve_bundle.gap_connections`),
never a straight line across them. The time axis (the bottom plot's) is a
:class:`~.time_axis.TimeAxis`, laid out once per strip of time instead of at every scroll; the plots
above it have none, and draw its ticks as their time grid (:meth:`~.time_axis.TimeAxis.grid_levels`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Signal
from PySide6.QtGui import QColor

from vgyro_gui.acquisition.live_session import LiveHistory
from vgyro_gui.gui.acquisition.curve_bundle import (
    BundledCurve,
    CurveBundle,
    gap_connections,
    peak_decimate,
    too_few_to_reduce,
)
from vgyro_gui.gui.acquisition.legend_strip import LegendStrip
from vgyro_gui.gui.acquisition.peak_cache import PeakCache
from vgyro_gui.gui.acquisition.time_axis import TimeAxis
from vgyro_gui.gui.widgets.palette import gyro_colour

MARKER_COLOUR = "#7a4fb0"
#: the axis title of overlaid plots, by their units
QUANTITIES = {"deg/s": "rate", "m/s²": "acceleration", "°C": "temperature", "µT": "field"}
#: up to this many gyros get a plot each; more are overlaid, in this many plots
STACK_MAX = 4
#: pixels per decimation bin: a curve alone gets bins of one pixel; overlaid noisy curves cost
#: their pixels' worth of painting each, so bins of two (and a redraw per two pixels of new data)
SINGLE_BIN_PX = 1.0
OVERLAID_BIN_PX = 2.0
#: static text (axis titles) is painted once into a pixmap, then copied at each redraw
_CACHED = pg.QtWidgets.QGraphicsItem.CacheMode.DeviceCoordinateCache


def plot_groups(selected: Sequence[int]) -> list[list[int]]:
    """The gyros of each plot: one each up to :data:`STACK_MAX`, else the chosen ones in order, split
    into :data:`STACK_MAX` near-equal overlaid groups (painting cost grows with each curve's height,
    so 24 gyros in 4 plots cost a quarter of 24 in one); one empty plot when none is chosen."""
    chosen = list(selected)
    if len(chosen) <= STACK_MAX:
        return [[i] for i in chosen] or [[]]
    return [list(map(int, part)) for part in np.array_split(chosen, STACK_MAX)]


class LivePlots(pg.GraphicsLayoutWidget):
    """Plots of the chosen gyros' rates (deg/s) against time (s), x axes linked.

    Parameters
    ----------
    n_gyros : int
        Gyros, named gyro1.. until :meth:`set_channels` names them.
    window_s : float
        The time span shown while following the live data, s.

    Signals
    -------
    following_changed(bool)
        False when the operator took over the view (zoom, pan), True when it follows again.
    """

    following_changed = Signal(bool)

    def __init__(self, n_gyros: int = 3, window_s: float = 60.0, parent=None) -> None:
        super().__init__(parent)
        self.setBackground("w")
        self.window_s = float(window_s)
        self.frozen = False
        self._following = True
        self._history: LiveHistory | None = None
        self.frame_s = 0.01  # the source's frame interval, s: a longer step between frames is a gap
        self._peaks = PeakCache()  # the history's decimated bins, from one redraw to the next
        self._frozen_data: tuple[np.ndarray, np.ndarray] | None = None
        self._drawn_to = -np.inf  # t of the newest frame drawn while following
        self._drawing = False  # True while _draw moves the view itself
        self._bin_px = SINGLE_BIN_PX
        self._markers: list[tuple[float, str]] = []
        self.names = [f"gyro{i + 1}" for i in range(n_gyros)]
        self.selected = list(range(n_gyros))
        self._source_columns = list(range(n_gyros))  # the history column of each name
        self.units = "deg/s"
        self.plots: list[pg.PlotItem] = []
        self.bundles: list[CurveBundle] = []  # the curves of each plot, drawn by one item
        self.curves: list[BundledCurve] = []  # every curve, in the order of :attr:`columns`
        self.draws = 0  # redraws done (frames handed to the curves)
        self._columns: list[int] = []  # the history column each curve draws
        self._message = "No data yet: connect a source"
        self._build()

    def set_channels(
        self,
        names: Sequence[str],
        selected: Sequence[int] | None = None,
        *,
        columns: Sequence[int] | None = None,
        units: str = "deg/s",
    ) -> None:
        """Channels called ``names``; draw those of ``selected`` (indices; all when None).

        ``columns``: the history column of each name (default: in order; the other channels' history
        holds every kind, the plots show one), ``units``: their axis units (deg/s for gyros, m/s² for
        accelerometers, °C for temperatures)."""
        self.names = list(names)
        self.selected = list(range(len(self.names))) if selected is None else [int(i) for i in selected]
        self._source_columns = list(range(len(self.names))) if columns is None else [int(c) for c in columns]
        self.units = units
        self._build()

    def set_selected(self, selected: Sequence[int]) -> None:
        """Draw the gyros with indices ``selected`` (one plot each up to :data:`STACK_MAX`, else overlaid)."""
        chosen = sorted({int(i) for i in selected if 0 <= int(i) < len(self.names)})
        if chosen != self.selected:
            self.selected = chosen
            self._build()
            self.refresh()

    @property
    def columns(self) -> list[int]:
        """The history column each of :attr:`curves` draws (the gyro's index for gyros)."""
        return list(self._columns)

    @property
    def overlaid(self) -> bool:
        """Whether the chosen gyros share plots (more than :data:`STACK_MAX` of them)."""
        return len(self.selected) > STACK_MAX

    def _build(self) -> None:
        """(Re)make the plots for the chosen gyros; the x range and the markers carry over."""
        x_range = self.plots[0].getViewBox().viewRange()[0] if self.plots else None
        self.clear()
        self.plots, self.bundles, self.curves, self._columns = [], [], [], []
        self.legends: list[LegendStrip] = []  # the overlaid plots' legends, top to bottom
        groups = plot_groups(self.selected)
        self._groups = groups
        self._bin_px = SINGLE_BIN_PX if len(self.selected) <= STACK_MAX else OVERLAID_BIN_PX
        for row, group in enumerate(groups):
            # the time axis (the bottom plot's; the others hide theirs) laid out once per strip of
            # time, not at every scroll (time_axis)
            axes = {"bottom": TimeAxis()} if row == len(groups) - 1 else None
            # no context menus: never shown, and made eagerly they were a fifth of a rebuild (connect)
            plot = self.addPlot(row=row, col=0, axisItems=axes, enableMenu=False)
            plot.showGrid(x=True, y=True, alpha=0.25)
            # overlaid: the legend names them, the axis says what they are; several overlaid plots
            # are short (24 gyros: four of about 75 px), so their axes say the unit alone
            label = self.names[group[0]] if len(group) == 1 else QUANTITIES.get(self.units, "value")
            if len(group) > 1 and len(groups) > 1:
                label = ""
            plot.setLabel("left", label if group else "no channel chosen", units=self.units)
            plot.getAxis("left").setWidth(72)
            plot.getAxis("left").setCacheMode(_CACHED)  # its labels and grid change with the y range only
            # "(x0.001)" on an axis misreads as a scale of the data; the hidden top and right axes
            # too, or each would re-typeset its (unseen) title at every scroll (~1.7 ms a redraw)
            for side in ("left", "bottom", "top", "right"):
                plot.getAxis(side).enableAutoSIPrefix(False)
            for side in ("left", "bottom"):
                plot.getAxis(side).label.setCacheMode(_CACHED)  # text: drawn once, then a pixmap
            plot.getViewBox().disableAutoRange()
            plot.getViewBox().sigRangeChangedManually.connect(self._taken_over)
            bundle = CurveBundle([gyro_colour(i) for i in group])
            plot.addItem(bundle)
            self.curves.extend(bundle.curves)
            self._columns.extend(self._source_columns[i] for i in group)
            if len(group) > 1:  # one strip along the top (two rows beyond 8 gyros), to fit a short plot
                legend = LegendStrip(bundle.curves, [self.names[i] for i in group])
                legend.setParentItem(plot.getViewBox())
                self.legends.append(legend)
            self.bundles.append(bundle)
            if self.plots:
                plot.setXLink(self.plots[0])
                self.plots[-1].hideAxis("bottom")  # its time grid is drawn by its bundle
                self.plots[-1].getViewBox().sigYRangeChanged.connect(self._draw_x_grid)
            self.plots.append(plot)
        self.plots[-1].setLabel("bottom", "time", units="s")
        self.plots[-1].getViewBox().sigResized.connect(self._draw_x_grid)
        self.plots[0].getViewBox().sigXRangeChanged.connect(self._x_range_changed)
        if x_range is not None:
            self.plots[0].setXRange(*x_range, padding=0.0)
        self._status = pg.TextItem("", color="#555", anchor=(0.5, 0.5))
        self.plots[0].addItem(self._status, ignoreBounds=True)
        markers, self._markers = self._markers, []
        for t, label in markers:
            self.add_marker(t, label)
        self.show_message(self._message)

    # -- data ------------------------------------------------------------------------------------

    def set_history(self, history: LiveHistory | None, frame_s: float | None = None) -> None:
        """Draw from ``history`` (None: nothing), whose frames come every ``frame_s`` seconds (the
        source's 1 / rate: the curves break where frames are missing); markers are cleared."""
        self._history = history
        if frame_s is not None:
            self.frame_s = float(frame_s)
        self._peaks.clear()
        self.frozen = False
        self._frozen_data = None
        self.clear_markers()
        self.redraw()

    @property
    def following(self) -> bool:
        """Whether the x range follows the newest data."""
        return self._following

    def follow(self) -> None:
        """Follow the newest data again (last ``window_s`` s) with the y axes autoscaled."""
        self._drawn_to = -np.inf
        self._set_following(True)
        self.redraw()

    def set_window(self, seconds: float) -> None:
        """Show the last ``seconds`` while following (y axes refitted)."""
        self.window_s = float(seconds)
        self.follow()

    def set_frozen(self, frozen: bool) -> None:
        """Stop (True) or resume (False) redrawing; the data keeps arriving meanwhile.

        While frozen the view shows a copy of the frames held at the moment of freezing, and can
        still be zoomed and panned over all of it.
        """
        self.frozen = bool(frozen)
        history = self._history
        if frozen and history is not None:
            self._frozen_data = (history.t.copy(), history.rates.copy())
        else:
            self._frozen_data = None
        self._draw()

    def redraw(self) -> None:
        """Move the view to the newest data (when following) and redraw (GUI thread, ~30 Hz).

        A no-op while frozen, and while following when the newest frame is less than a bin's worth
        of time (one pixel, two when overlaid) newer than the last one drawn: the picture would not
        change.
        """
        if self.frozen:
            return
        history = self._history
        if self._following and history is not None and len(history):
            bin_s = self._bin_seconds(self.window_s)
            newest = float(history.t[-1])
            if self._drawn_to <= newest < self._drawn_to + bin_s:
                return
            self._drawn_to = newest
        self._draw()

    def refresh(self) -> None:
        """Redraw now, even if less than a bin's worth of new data came (unless frozen)."""
        self._drawn_to = -np.inf
        self.redraw()

    def _draw(self) -> None:
        """Give the curves the frames in view (two bins before, one after, and a frame), peak-decimated to the
        plot's width: the work per redraw depends on the pixels, not on the hour held."""
        if self._frozen_data is not None:
            t, rates = self._frozen_data
        elif self._history is not None:
            t, rates = self._history.t, self._history.rates
        else:
            return
        if len(t) == 0:
            for bundle in self.bundles:
                bundle.set_data(t[:0], rates[:0, : len(bundle.curves)])
            self.show_message("Waiting for data...")
            self._draw_x_grid()
            return
        self.show_message("" if self.selected else "No gyro chosen: pick some with Channels")
        if self._following and not self.frozen:
            # the right edge just after the newest frame's bin, on the bins' grid: a redraw then
            # scrolls by whole bins (pixels), and the curves' image is shifted, not painted again
            bin_s = self._bin_seconds(self.window_s)
            x1 = (math.floor(float(t[-1]) / bin_s) + 1) * bin_s
            x0 = x1 - self.window_s
            if x0 < t[0] and len(self._history) < self._history.capacity:
                # the first window since the start (or a clear): a fixed time axis from the first frame
                # on, filled from the left, as on a strip chart (the same bins and pixels all along)
                x0, x1 = float(t[0]), float(t[0]) + self.window_s
            self._drawing = True  # the range change below is ours, not a pan to draw for
            self.plots[0].setXRange(x0, x1, padding=0.0)
            self._drawing = False
        x0, x1 = self.visible_range()
        bin_s = self._bin_seconds(x1 - x0)
        # a frame and a bin or two beyond each edge too, so the lines run to the plot's borders; two
        # on the left, so that the curves' image scrolled holds no line the view could show that the
        # new points lack (curve_image: the view's clip can take a pixel beyond its edge)
        lo = max(0, int(np.searchsorted(t, x0 - 2 * bin_s, "left")) - 1)
        hi = min(len(t), int(np.searchsorted(t, x1 + bin_s, "right")) + 1)
        if not self._columns:
            self._draw_x_grid()
            return
        if self._frozen_data is None:  # the history: its complete bins are kept from redraw to redraw
            first = self._history.appended - len(t)
            x, y = self._peaks.decimate(t, rates, self._columns, bin_s, lo, hi, first)
        else:
            x, y = peak_decimate(t[lo:hi], rates[lo:hi][:, self._columns], bin_s)
        # points a frame apart, or a bin apart when reduced: a longer step is frames missing
        step_s = self.frame_s if too_few_to_reduce(t[lo:hi], bin_s) else max(bin_s, self.frame_s)
        connect = gap_connections(x, step_s)
        start = 0
        for bundle in self.bundles:
            bundle.set_data(x, y[:, start : start + len(bundle.curves)], connect)
            start += len(bundle.curves)
        self.draws += 1
        if self._following and len(y):
            self._scale_y(y.min(axis=0), y.max(axis=0))
        self._draw_x_grid()
        for plot in self.plots:  # the new ranges now: pyqtgraph would apply them at the start of the
            plot.getViewBox().updateMatrix()  # paint, which schedules a second paint of every plot

    def _bin_seconds(self, span_s: float) -> float:
        """The decimation bin, s, for a view ``span_s`` seconds wide: one pixel, two when overlaid."""
        return self._bin_px * span_s / max(1.0, self.plots[0].getViewBox().width())

    def _draw_x_grid(self, *args: object) -> None:
        """The time grid of the plots above the bottom one: the bottom axis's ticks, in its pens."""
        if len(self.plots) < 2:
            return
        levels = self.plots[-1].getAxis("bottom").grid_levels()
        for plot, bundle in zip(self.plots[:-1], self.bundles):
            y0, y1 = plot.getViewBox().viewRange()[1]
            bundle.set_x_grid(levels, y0, y1)

    def _scale_y(self, lows: np.ndarray, highs: np.ndarray) -> None:
        """Fit each y axis to its gyros shown (``lows``, ``highs``: per curve), with hysteresis (the
        axes are redrawn only when the data leaves the range or fills less than half of it)."""
        start = 0
        legends = iter(self.legends)
        for plot, group in zip(self.plots, self._groups):
            low, high = (
                float(lows[start : start + len(group)].min()),
                float(highs[start : start + len(group)].max()),
            )
            start += len(group)
            y0, y1 = plot.getViewBox().viewRange()[1]
            # an overlaid plot's legend strip covers its top: room above the data for it, so that
            # no curve runs under it (an accelerometer's 9.8 m/s² did)
            legend = next(legends) if len(group) > 1 else None
            height = max(1.0, plot.getViewBox().height())
            covered = min(0.5, legend.boundingRect().height() / height) if legend is not None else 0.0
            pad = 0.08 * ((high - low) or abs(high) or 1.0)
            top = high + pad + covered * (high - low + 2 * pad) / (1.0 - covered)
            if low < y0 or high > y1 - (y1 - y0) * covered or (high - low) < 0.5 * (y1 - y0):
                plot.setYRange(low - pad, top, padding=0.0)

    def _x_range_changed(self, *args: object) -> None:
        """Zoom and pan: draw what the new view shows (the curves hold the old view's frames only)."""
        if not self._drawing and (self.frozen or not self._following):
            self._draw()

    def visible_range(self) -> tuple[float, float]:
        """The x range shown, s."""
        x0, x1 = self.plots[0].getViewBox().viewRange()[0]
        return float(x0), float(x1)

    def curve_lengths(self) -> list[int]:
        """Points given to each curve (the frames in view and a bin or two either side, or two per bin
        when there are more frames than bins)."""
        lengths = []
        for curve in self.curves:
            x, _ = curve.getOriginalDataset()
            lengths.append(0 if x is None else len(x))
        return lengths

    # -- markers and messages ----------------------------------------------------------------------

    def add_marker(self, t: float, label: str) -> None:
        """Draw an operator event marker at time ``t`` (s) on every plot, labelled on the top one."""
        self._markers.append((t, label))
        pen = pg.mkPen(MARKER_COLOUR, width=1.5, style=pg.QtCore.Qt.DashLine)
        label_opts = {"position": 0.9, "color": MARKER_COLOUR, "fill": pg.mkBrush(QColor(255, 255, 255, 220))}
        for i, plot in enumerate(self.plots):
            line = pg.InfiniteLine(
                pos=t, angle=90, movable=False, pen=pen, label=label if i == 0 else None, labelOpts=label_opts
            )
            plot.addItem(line, ignoreBounds=True)

    @property
    def markers(self) -> list[tuple[float, str]]:
        """The markers drawn: (t in s, label)."""
        return list(self._markers)

    def marker_lines(self) -> list[pg.InfiniteLine]:
        """The marker lines on the top plot (one per marker)."""
        return [item for item in self.plots[0].items if isinstance(item, pg.InfiniteLine)]

    def clear_markers(self) -> None:
        """Remove every marker line."""
        self._markers.clear()
        for plot in self.plots:
            for item in list(plot.items):
                if isinstance(item, pg.InfiniteLine):
                    plot.removeItem(item)

    def show_message(self, text: str) -> None:
        """A grey note in the middle of the top plot (empty string hides it)."""
        if text == self._message and not text and not self._status.isVisible():
            return  # hidden already (the common case, at every redraw)
        self._message = text
        self._status.setText(text)
        self._status.setVisible(bool(text))
        if text:
            (x0, x1), (y0, y1) = self.plots[0].getViewBox().viewRange()
            self._status.setPos((x0 + x1) / 2, (y0 + y1) / 2)

    # -- interaction -------------------------------------------------------------------------------

    def _taken_over(self, *args: object) -> None:
        self._set_following(False)
        self._draw()

    def _set_following(self, following: bool) -> None:
        if following != self._following:
            self._following = following
            self.following_changed.emit(following)


def visible_stats(history: LiveHistory, x0: float, x1: float) -> list[tuple[int, float, float, float]]:
    """Per gyro, over the frames with ``x0 <= t <= x1``: (samples, rate Hz, mean, 1-sigma in deg/s).

    The rate is by the plots' own clock, the time axis: the frames in view over the time they span
    (a frame missing lowers it; a burst that queued on the port does not raise it). The host clock
    is compared with it apart (:meth:`~vgyro_gui.workspace.live_state.LiveState.check_clock`: a
    warning when the two disagree), never mixed in: a figure by the host clock beside an axis by
    the sequence numbers read 1585 Hz after a backlog. NaN when fewer than 2 frames are in view.
    """
    window = history.window(x0, x1)
    n, means, sigmas = history.stats(window)  # block sums: not 60,000 x 24 samples every 0.4 s
    if n < 2:
        return [(n, float("nan"), float("nan"), float("nan"))] * history.rates.shape[1]
    t = history.t[window]
    span = float(t[-1] - t[0])
    rate_hz = (n - 1) / span if span > 0 else float("nan")
    return [(n, rate_hz, float(m), float(s)) for m, s in zip(means, sigmas)]
