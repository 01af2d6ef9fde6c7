r"""The Fusion tab's plots: the paper's Figures 5-9, the running 1-sigma, Allan deviations, dynamic check,
and the bandwidth pages (:mod:`~vgyro_gui.gui.fusion.bandwidth_plots`: frequency response, trade-off).

Each page draws core results and what the fusion's worker made of them for drawing
(:mod:`~vgyro_gui.gui.fusion.run_drawing`: previews while the filters run, then a finished drawing);
nothing record-length is computed or drawn here. The time-domain curves of the record (the drift, VG1,
VG2, the ARMA page) are :class:`~vgyro_gui.gui.fusion.level_curve.LevelCurve`\ s: min/max levels read for
the bins in view at the plot's pixel width (a one-sample spike shows at every zoom); the short ones
(running 1-sigma, the dynamic check) are plain curves with pyqtgraph's peak downsampling.

Colours come from :mod:`vgyro_gui.gui.widgets.palette` (a gyro has its Allan tab colour). VG1 is drawn
narrow on top of a broad, translucent VG2, so both show where they coincide. The y range of the
VG1 vs VG2 page ignores the filters' warm-up (their start-up transient), which stays drawn, shaded,
and clipped. The time-domain pages carry their legend in a row above the plot, on a white ground,
never over the data; so do the report's figures of them.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import shiboken6
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QScrollArea, QTabWidget, QWidget

from vgyro_gui.core.fusion.pipeline import FusionResult
from vgyro_gui.gui.fusion.bandwidth_plots import METHOD_STYLE, ResponsePage, TradeoffPage
from vgyro_gui.gui.fusion.level_curve import LevelCurve
from vgyro_gui.gui.fusion.run_drawing import FinishedDrawing, PreviewFrame, RunStart
from vgyro_gui.gui.fusion.units import ShownRates
from vgyro_gui.gui.widgets.allan_plot import AllanPlot, LogAxis
from vgyro_gui.gui.widgets.palette import OUTPUT_COLOURS, gyro_colour, output_pen, output_z

#: one colour per output, used by every page (and the live view): the palette's
VG1_COLOR = OUTPUT_COLOURS["vg1"]
VG2_COLOR = OUTPUT_COLOURS["vg2"]
MEAN_COLOR = OUTPUT_COLOURS["mean"]
#: the legends' ground and frame
LEGEND_BRUSH = (255, 255, 255, 225)
LEGEND_PEN = "#c8c8c8"
#: the VG1 vs VG2 page's y range: the outputs after the warm-up, plus this fraction on each side
Y_MARGIN = 0.08
AXIS_COLOR = "#303030"
#: the drift page's legend line above its plots, pixels
LEGEND_WIDTH, LEGEND_HEIGHT = 330, 20
#: the least height of each gyro's drift plot, pixels (its axis label fits; more gyros scroll)
GYRO_PLOT_MIN_HEIGHT = 125


def styled_plot(plot: pg.PlotItem, title: str, left: str, bottom: str = "time (s)") -> pg.PlotItem:
    """Dark axes and labels on the white background, a grid and a legend; returns ``plot``."""
    plot.setTitle(title, color=AXIS_COLOR, size="10pt")
    for side, label in (("left", left), ("bottom", bottom)):
        axis = plot.getAxis(side)
        axis.setPen(AXIS_COLOR)
        axis.setTextPen(AXIS_COLOR)
        axis.enableAutoSIPrefix(False)
        plot.setLabel(side, label, color=AXIS_COLOR)
    plot.showGrid(x=True, y=True, alpha=0.25)
    plot.addLegend(offset=(-10, 4), labelTextColor=AXIS_COLOR, colCount=4, brush=LEGEND_BRUSH, pen=LEGEND_PEN)
    return plot


def legend_above(layout: pg.GraphicsLayout, plot: pg.PlotItem, columns: int = 6) -> pg.LegendItem:
    """Move ``plot``'s legend out of its data to a row of ``layout`` above it (row 0; the plot is in
    row 1), at the right; the row grows with the legend, and the curves named later join it."""
    plot.legend.scene().removeItem(plot.legend)
    spacer = layout.addLabel("", row=0, col=0)
    legend = pg.LegendItem(labelTextColor=AXIS_COLOR, colCount=columns, brush=LEGEND_BRUSH, pen=LEGEND_PEN)
    legend.setParentItem(layout)
    legend.anchor(itemPos=(1, 0), parentPos=(1, 0), offset=(-8, 2))

    def fit_row() -> None:
        if shiboken6.isValid(layout) and shiboken6.isValid(legend):  # not while the page is destroyed
            layout.layout.setRowFixedHeight(0, max(LEGEND_HEIGHT, legend.height()) + 4)

    legend.geometryChanged.connect(fit_row)
    fit_row()
    spacer.setMaximumHeight(1)
    plot.legend = legend  # pyqtgraph adds a named item to plot.legend
    return legend


def curve(plot: pg.PlotItem, color: str, name: str | None, width: float = 1.2) -> pg.PlotDataItem:
    """A peak-downsampled, clip-to-view line."""
    return _downsampled(plot.plot([], [], pen=pg.mkPen(color, width=width), name=name))


def output_curve(plot: pg.PlotItem, key: str, name: str | None, width: float = 1.6) -> pg.PlotDataItem:
    """A fused output's line (``key`` "vg1", "vg2", "mean", "truth") with its palette pen and stacking."""
    item = _downsampled(plot.plot([], [], pen=output_pen(key, width), name=name))
    item.setZValue(output_z(key))
    return item


def _downsampled(item: pg.PlotDataItem) -> pg.PlotDataItem:
    item.setDownsampling(auto=True, method="peak")
    item.setClipToView(True)
    return item


def padded_range(lo: float, hi: float) -> tuple[float, float]:
    """``(lo, hi)`` widened by :data:`Y_MARGIN` of the span on each side (of the value when no span)."""
    pad = Y_MARGIN * (hi - lo) if hi > lo else max(abs(hi), 1e-12) * Y_MARGIN
    return lo - pad, hi + pad


class FusionPlots(QTabWidget):
    """Pages: drift with VG outputs, VG1 vs VG2, ARMA model, running 1-sigma, Allan, dynamic."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setDocumentMode(True)
        self.shown = ShownRates()  # every rate curve and rate axis label, in the display unit
        self._drift = pg.GraphicsLayoutWidget()
        self._drift.setBackground("w")
        drift_page = QScrollArea()  # one plot per gyro: many gyros scroll, each keeps a readable height
        drift_page.setWidget(self._drift)
        drift_page.setWidgetResizable(True)
        drift_page.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.addTab(drift_page, "Drift (Fig. 5)")
        self._layouts: dict[int, pg.GraphicsLayout] = {}  # id(plot) -> its page's layout (with legend)
        self.compare = self._page("VG1 vs VG2 (Fig. 7-9)", "Virtual gyroscope outputs", "rate ({unit})")
        self.arma = self._page("ARMA (Fig. 6)", "VG1 output and the ARMA model", "rate ({unit})")
        self.running = self._page(
            "Running 1σ", "1σ of each output from the end of the warm-up", "1σ ({unit})", "samples"
        )
        self.running.setLogMode(x=True, y=True)
        self.allan = AllanPlot(units="deg/s")
        self.allan.legend.setColumnCount(2)  # shorter: in the top right, above the curves there
        self.addTab(self.allan, "Allan")
        self.dynamic = self._page("Dynamic", "Turntable profile through the filters", "rate ({unit})")
        self.response = ResponsePage(
            self._log_page("Response", "Frequency response", "gain relative to DC", "f (Hz)")
        )
        self.tradeoff = TradeoffPage(
            self._log_page(
                "Trade-off", "Trade-off: static 1σ against bandwidth", "1σ ({unit})", "bandwidth (Hz)"
            )
        )
        self._gyro_plots: list[pg.PlotItem] = []
        self._drift_curves: list[tuple[pg.PlotDataItem, pg.PlotDataItem, pg.PlotDataItem]] = []
        self._warmup_regions: list[pg.LinearRegionItem] = []
        self._compare_curves = (
            output_curve(self.compare, "vg1", "VG1"),
            output_curve(self.compare, "vg2", "VG2"),
        )
        self._compare_warmup = self._warmup_region(self.compare)
        self._arma_curves = (
            curve(self.arma, VG1_COLOR, "VG1 output", 1.4),
            curve(self.arma, "#009E73", "ARMA one-step prediction", 1.4),
        )
        self._running_curves: dict[str, pg.PlotDataItem] = {}
        self._dynamic_curves = {
            key: output_curve(self.dynamic, key, label, width)
            for key, label, width in (
                ("truth", "true rate", 2.0),
                ("mean", "plain mean", 1.0),
                ("vg1", "VG1", 1.6),
                ("vg2", "VG2", 1.6),
            )
        }
        self._names: tuple[str, ...] = ()
        self._start: RunStart | None = None  # of the run drawn
        self._levels: dict[int, LevelCurve] = {}  # id(item) -> the item's LevelCurve, once it has had one
        self._compare_range: tuple[float, float] | None = None  # deg/s

    @property
    def compare_curves(self) -> tuple[pg.PlotDataItem, pg.PlotDataItem]:
        """The VG1 and VG2 curves of the "VG1 vs VG2" page (read-only access, e.g. to watch redraws)."""
        return self._compare_curves

    def _page(self, tab: str, title: str, left: str, bottom: str = "time (s)") -> pg.PlotItem:
        """A time-domain page: a plot under its legend row."""
        widget = pg.GraphicsLayoutWidget()
        widget.setBackground("w")
        self.addTab(widget, tab)
        plot = styled_plot(widget.ci.addPlot(row=1, col=0), title, left, bottom)
        self.shown.label(plot, "left", left)
        legend_above(widget.ci, plot)
        self._layouts[id(plot)] = widget.ci
        return plot

    @staticmethod
    def _warmup_region(plot: pg.PlotItem) -> pg.LinearRegionItem:
        """The shaded warm-up (left out of the metrics) at the start of ``plot``."""
        region = pg.LinearRegionItem(brush=pg.mkBrush(120, 120, 120, 30), pen=pg.mkPen(None), movable=False)
        region.setZValue(-10)
        plot.addItem(region, ignoreBounds=True)
        return region

    def _log_page(self, tab: str, title: str, left: str, bottom: str) -> pg.PlotItem:
        widget = pg.PlotWidget(
            background="w", axisItems={"left": LogAxis("left"), "bottom": LogAxis("bottom")}
        )
        self.addTab(widget, tab)
        plot = styled_plot(widget.getPlotItem(), title, left, bottom)
        self.shown.label(plot, "left", left)
        plot.setLogMode(x=True, y=True)
        plot.legend.setColumnCount(1)
        return plot

    # ------------------------------------------------------------- figures
    def figures(self) -> list[tuple[str, object]]:
        """(title, pyqtgraph item) of every page with data, for the report's PNG export."""
        page = self._layouts.get
        pages = [
            ("Each gyro's drift with both virtual gyroscopes", self._drift.ci),
            ("VG1 against VG2", page(id(self.compare))),
            ("ARMA model against VG1's output", page(id(self.arma))),
            ("Running 1σ of each output", page(id(self.running))),
            ("Allan deviation of VG1 and VG2 against the single gyros", self.allan.plot),
        ]
        if self._dynamic_curves["truth"].xData is not None and len(self._dynamic_curves["truth"].xData):
            pages.append(("Dynamic check: turntable profile", page(id(self.dynamic))))
        if self.response.curves:
            pages.append(("Frequency response of each output", self.response.plot))
        if self.tradeoff.marks:
            pages.append(("Trade-off: static 1σ against bandwidth", self.tradeoff.plot))
        return pages

    # ------------------------------------------------------------- drawing
    def clear_results(self) -> None:
        """Forget the last run (a new recording)."""
        self._start = None
        self._compare_range = None
        drift = [item for curves in self._drift_curves for item in curves]
        for item in [*self._compare_curves, *self._arma_curves, *self._dynamic_curves.values(), *drift,
                     *self._running_curves.values()]:  # fmt: skip
            self._plain(item, [], [])
        self.allan.clear()
        self.response.clear()
        self.tradeoff.clear()

    def show_partial(self, frame: PreviewFrame) -> None:
        """Draw the outputs filtered so far (called while the filters run): the worker's previews."""
        if frame.start is not self._start:
            self._start_run(frame.start)
        for k, key in enumerate(("vg1", "vg2")):
            if key not in frame.levels:
                continue
            for item in [self._compare_curves[k], *(curves[k] for curves in self._drift_curves)]:
                self._follow(item, frame.levels[key])
            self._show_running(key, *frame.running[key])
        self._set_compare_range(frame.compare_range)

    def show_result(self, r: FusionResult, drawing: FinishedDrawing) -> None:
        """Draw a finished run on every page (``drawing``: what its worker made of it for the plots)."""
        if drawing.start is not self._start:
            self._start_run(drawing.start)
        levels = drawing.levels
        for k, key in enumerate(("vg1", "vg2")):
            self._level_curve(self._compare_curves[k]).set_levels(levels[key])
            for curves in self._drift_curves:
                self._level_curve(curves[k]).set_levels(levels[key])
        for key, (k, sigma) in drawing.running.items():
            self._show_running(key, k, sigma)
        self._set_compare_range(drawing.compare_range)
        for item, key in zip(self._arma_curves, ("vg1", "arma")):
            self._level_curve(item).set_levels(drawing.arma_detail[key], levels[key])
        self.arma.setTitle(f"VG1 output and its {r.arma.message}", color=AXIS_COLOR, size="10pt")
        first = r.warmup_samples / r.rate_hz
        last = (min(r.samples, r.warmup_samples + int(30 * r.rate_hz)) - 1) / r.rate_hz
        self.arma.setXRange(first, last, padding=0.02)
        self.arma.enableAutoRange(axis="y")
        self.arma.setAutoVisible(y=True)
        self._show_allan(r)
        self._show_dynamic(r)
        self.response.show_result(r, drawing.responses)
        self.tradeoff.show_result(r, r.tradeoff)

    def _level_curve(self, item: pg.PlotDataItem) -> LevelCurve:
        if id(item) not in self._levels:
            self._levels[id(item)] = LevelCurve(item, self.shown.set_data)
        return self._levels[id(item)]

    def _follow(self, item: pg.PlotDataItem, levels) -> None:
        """Draw ``item`` from ``levels`` that are growing (a preview): bound once, then drawn again."""
        curve = self._level_curve(item)
        if curve.sources == (levels,):
            curve.refresh()
        else:
            curve.set_levels(levels)

    def _plain(self, item: pg.PlotDataItem, x, y) -> None:
        """Draw ``item`` with ``x`` and ``y`` [deg/s] as given (no levels followed)."""
        if id(item) in self._levels:
            self._levels[id(item)].set_levels()
        self.shown.set_data(item, x, y)

    def _show_allan(self, r: FusionResult) -> None:
        """The single gyros (their Allan tab colours), the mean, VG2 broad under VG1, the comparisons."""
        self.allan.clear()
        for i, name in enumerate(r.names):
            self.allan.add_curve(name, r.allan[name], gyro_colour(i), band=False, width=1.4)
        for key, label in (("mean", "plain mean"), ("vg2", "VG2"), ("vg1", "VG1")):
            pen = output_pen(key, 2.0)
            self.allan.add_curve(label, r.allan[key], pen.color(), band=False, width=pen.widthF())
            self.allan.curve_item(label).setZValue(output_z(key))
        further = [key for key in r.metrics if key not in ("mean", "vg1", "vg2")]  # r.outputs' keys
        for key in further:  # the comparison at equal bandwidth (dashed), the smoothed VGs
            label, color, style = METHOD_STYLE.get(key, (key.replace("_", " "), "#444444", Qt.SolidLine))
            self.allan.add_curve(label, r.allan[key], color, band=False, width=1.4)
            self.allan.curve_item(label).setPen(pg.mkPen(color, width=1.4, style=style))

    def _set_compare_range(self, found: tuple[float, float] | None) -> None:
        """The compare page's y range from the outputs' (min, max) after the warm-up [deg/s], padded."""
        if found is not None:
            self._compare_range = padded_range(*found)
            self._show_compare_range()

    def _show_compare_range(self) -> None:
        if self._compare_range is not None:
            lo, hi = self._compare_range
            self.compare.setYRange(lo * self.shown.scale, hi * self.shown.scale, padding=0)

    def _show_dynamic(self, r: FusionResult) -> None:
        trace = None if r.dynamic is None else r.dynamic.trace
        for key, item in self._dynamic_curves.items():
            self.shown.set_data(item, *(([], []) if trace is None else (trace.t, getattr(trace, key))))

    def _start_run(self, start: RunStart) -> None:
        """A new run: (re)build one plot per gyro, draw the raw drift and the gyros' running 1-sigma."""
        self._start = start
        n = len(start.drift)
        if len(self._gyro_plots) != n:
            self._build_gyro_plots(n)
        for i, (vg1, vg2, raw) in enumerate(self._drift_curves):
            self._level_curve(raw).set_levels(start.drift[i])
            self._plain(vg1, [], [])
            self._plain(vg2, [], [])
            self._show_running(f"gyro{i}", *start.gyro_running[i])
        for region in [*self._warmup_regions, self._compare_warmup]:
            region.setRegion((0.0, start.warmup / start.rate_hz))
        for item in [*self._compare_curves, *self._arma_curves]:
            self._plain(item, [], [])
        for key in ("vg1", "vg2", "mean"):
            if key in self._running_curves:
                self.shown.set_data(self._running_curves[key], [], [])

    def _build_gyro_plots(self, n: int) -> None:
        """One plot per gyro under a one-line legend of its own (a legend inside a plot hid the drift)."""
        gone = [item for curves in self._drift_curves for item in curves]
        self.shown.forget([*self._gyro_plots, *gone])
        for item in gone:
            self._levels.pop(id(item), None)
        self._drift.clear()
        self._gyro_plots, self._drift_curves, self._warmup_regions = [], [], []
        legend = pg.LegendItem(labelTextColor=AXIS_COLOR, colCount=3, brush=LEGEND_BRUSH, pen=LEGEND_PEN)
        self._drift.addItem(legend, row=0, col=0)
        for i in range(n):
            plot = self._drift.addPlot(row=i + 1, col=0)
            name = self._names[i] if i < len(self._names) else f"gyro{i + 1}"
            styled_plot(plot, "", "", "time (s)" if i == n - 1 else "")
            self.shown.label(plot, "left", f"{name} ({{unit}})")
            plot.setTitle(None)  # no empty title rows between the plots
            plot.legend.setVisible(False)
            if i:
                plot.setXLink(self._gyro_plots[0])
            raw = curve(plot, "#b9c0c8", "gyro drift (detrended)", 1.0)
            vg1, vg2 = output_curve(plot, "vg1", "VG1"), output_curve(plot, "vg2", "VG2")
            if not i:
                for item in (raw, vg1, vg2):
                    legend.addItem(item, item.name())
            region = pg.LinearRegionItem(
                brush=pg.mkBrush(120, 120, 120, 30), pen=pg.mkPen(None), movable=False
            )
            region.setZValue(-10)
            plot.addItem(region)
            self._gyro_plots.append(plot)
            self._drift_curves.append((vg1, vg2, raw))
            self._warmup_regions.append(region)
        legend.setMaximumWidth(LEGEND_WIDTH)
        self._drift.setMinimumHeight(LEGEND_HEIGHT + n * GYRO_PLOT_MIN_HEIGHT)
        self._drift.ci.layout.setRowFixedHeight(0, LEGEND_HEIGHT)
        self._drift.ci.layout.setAlignment(legend, Qt.AlignRight)
        self._drift.ci.setSpacing(2)

    def set_names(self, names: tuple[str, ...]) -> None:
        """Label the per-gyro plots and running-1σ curves with the recording's names."""
        self._names = names
        for i, plot in enumerate(self._gyro_plots):
            if i < len(names):
                self.shown.label(plot, "left", f"{names[i]} ({{unit}})")

    def _show_running(self, key: str, k: np.ndarray, sigma: np.ndarray) -> None:
        """Draw the running 1-sigma ``sigma`` [deg/s] at sample counts ``k`` of output or gyro ``key``."""
        if key not in self._running_curves:
            if key.startswith("gyro"):
                i = int(key[4:])
                label = self._names[i] if i < len(self._names) else f"gyro{i + 1}"
                self._running_curves[key] = curve(self.running, gyro_colour(i), label, 1.0)
            else:
                label = {"mean": "plain mean", "vg1": "VG1", "vg2": "VG2"}[key]
                self._running_curves[key] = output_curve(self.running, key, label, 1.8)
        self.shown.set_data(self._running_curves[key], k, sigma)

    def set_units(self, units: str) -> None:
        """Show every page's rates in ``units`` (one of ``core.display_units.DISPLAY_UNITS``): the curves,
        the axis labels, the Allan page and the trade-off (the run's data stay in deg/s)."""
        self.shown.set_units(units)
        self._show_compare_range()
        self.allan.set_units(units)
        self.tradeoff.set_units(units)
