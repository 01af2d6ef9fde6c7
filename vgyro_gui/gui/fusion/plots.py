"""The Fusion tab's plots: the paper's Figures 5-9, the running 1-sigma, Allan deviations, dynamic check,
and the bandwidth pages (:mod:`~vgyro_gui.gui.fusion.bandwidth_plots`: frequency response, trade-off).

Each page draws core results (and partial outputs while the filters run); nothing here computes more
than what a plot needs (the running 1-sigma, the ARMA model's one-step prediction). Long curves use
pyqtgraph's peak downsampling and clip-to-view, so 90,000-sample records redraw quickly.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QTabWidget, QWidget

from vgyro_gui.core.fusion.pipeline import FusionResult, PartialFusion
from vgyro_gui.gui.fusion.bandwidth_plots import METHOD_STYLE, ResponsePage, TradeoffPage
from vgyro_gui.gui.widgets.allan_plot import AllanPlot, LogAxis

#: one colour per output, used by every page (and the live view)
VG1_COLOR = "#1f6fb4"
VG2_COLOR = "#d6402b"
MEAN_COLOR = "#6b6b6b"
TRUTH_COLOR = "#111111"
GYRO_COLORS = ("#8fb58f", "#c2a46b", "#9b8fc4", "#7fb3c7", "#c48f9e", "#a0a0a0")
#: points of the running 1-sigma curves
RUNNING_POINTS = 600
AXIS_COLOR = "#303030"
#: the drift page's legend line above its plots, pixels
LEGEND_WIDTH, LEGEND_HEIGHT = 330, 20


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
    plot.addLegend(offset=(-10, 4), labelTextColor=AXIS_COLOR, colCount=4, frame=False)
    return plot


def curve(plot: pg.PlotItem, color: str, name: str | None, width: float = 1.2) -> pg.PlotDataItem:
    """A peak-downsampled, clip-to-view line."""
    item = plot.plot([], [], pen=pg.mkPen(color, width=width), name=name)
    item.setDownsampling(auto=True, method="peak")
    item.setClipToView(True)
    return item


def running_std(x: np.ndarray, start: int, points: int = RUNNING_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """The 1-sigma of ``x[start:k]`` at ~``points`` values of k (k - start >= 2): (k, std)."""
    tail = np.asarray(x[start:], dtype=float)
    if tail.size < 3:
        return np.empty(0), np.empty(0)
    centred = tail - tail[: min(tail.size, 1000)].mean()
    count = np.arange(1, tail.size + 1)
    mean = np.cumsum(centred) / count
    var = np.maximum(np.cumsum(centred**2) / count - mean**2, 0.0)
    pick = np.unique(np.geomspace(2, tail.size, points).astype(int)) - 1
    return start + pick + 1, np.sqrt(var[pick])


class FusionPlots(QTabWidget):
    """Pages: drift with VG outputs, VG1 vs VG2, ARMA model, running 1-sigma, Allan, dynamic."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setDocumentMode(True)
        self._drift = pg.GraphicsLayoutWidget()
        self._drift.setBackground("w")
        self.addTab(self._drift, "Drift (Fig. 5)")
        self.compare = self._page("VG1 vs VG2 (Fig. 7-9)", "Virtual gyroscope outputs", "rate (deg/s)")
        self.arma = self._page("ARMA (Fig. 6)", "VG1 output and the ARMA model", "rate (deg/s)")
        self.running = self._page(
            "Running 1σ", "1σ of each output from the end of the warm-up", "1σ (deg/s)", "samples"
        )
        self.running.setLogMode(x=True, y=True)
        self.allan = AllanPlot(units="deg/s")
        self.addTab(self.allan, "Allan")
        self.dynamic = self._page("Dynamic", "Turntable profile through the filters", "rate (deg/s)")
        self.response = ResponsePage(
            self._log_page("Response", "Frequency response", "gain relative to DC", "f (Hz)")
        )
        self.tradeoff = TradeoffPage(
            self._log_page(
                "Trade-off", "Trade-off: static 1σ against bandwidth", "1σ (deg/s)", "bandwidth (Hz)"
            )
        )
        self._gyro_plots: list[pg.PlotItem] = []
        self._drift_curves: list[tuple[pg.PlotDataItem, pg.PlotDataItem, pg.PlotDataItem]] = []
        self._warmup_regions: list[pg.LinearRegionItem] = []
        self._compare_curves = (curve(self.compare, VG1_COLOR, "VG1"), curve(self.compare, VG2_COLOR, "VG2"))
        self._arma_curves = (
            curve(self.arma, VG1_COLOR, "VG1 output", 1.4),
            curve(self.arma, "#2a9d4b", "ARMA one-step prediction", 1.4),
        )
        self._running_curves: dict[str, pg.PlotDataItem] = {}
        self._dynamic_curves = {
            key: curve(self.dynamic, color, label, width)
            for key, color, label, width in (
                ("truth", TRUTH_COLOR, "true rate", 2.0),
                ("mean", MEAN_COLOR, "plain mean", 1.0),
                ("vg1", VG1_COLOR, "VG1", 1.6),
                ("vg2", VG2_COLOR, "VG2", 1.6),
            )
        }
        self._names: tuple[str, ...] = ()
        self._fused_id = 0

    @property
    def compare_curves(self) -> tuple[pg.PlotDataItem, pg.PlotDataItem]:
        """The VG1 and VG2 curves of the "VG1 vs VG2" page (read-only access, e.g. to watch redraws)."""
        return self._compare_curves

    def _page(self, tab: str, title: str, left: str, bottom: str = "time (s)") -> pg.PlotItem:
        widget = pg.PlotWidget(background="w")
        self.addTab(widget, tab)
        return styled_plot(widget.getPlotItem(), title, left, bottom)

    def _log_page(self, tab: str, title: str, left: str, bottom: str) -> pg.PlotItem:
        widget = pg.PlotWidget(
            background="w", axisItems={"left": LogAxis("left"), "bottom": LogAxis("bottom")}
        )
        self.addTab(widget, tab)
        plot = styled_plot(widget.getPlotItem(), title, left, bottom)
        plot.setLogMode(x=True, y=True)
        plot.legend.setColumnCount(1)
        return plot

    # ------------------------------------------------------------- figures
    def figures(self) -> list[tuple[str, object]]:
        """(title, pyqtgraph item) of every page with data, for the report's PNG export."""
        pages = [
            ("Each gyro's drift with both virtual gyroscopes", self._drift.ci),
            ("VG1 against VG2", self.compare),
            ("ARMA model against VG1's output", self.arma),
            ("Running 1σ of each output", self.running),
            ("Allan deviation of VG1 and VG2 against the single gyros", self.allan.plot),
        ]
        if self._dynamic_curves["truth"].xData is not None and len(self._dynamic_curves["truth"].xData):
            pages.append(("Dynamic check: turntable profile", self.dynamic))
        if self.response.curves:
            pages.append(("Frequency response of each output", self.response.plot))
        if self.tradeoff.marks:
            pages.append(("Trade-off: static 1σ against bandwidth", self.tradeoff.plot))
        return pages

    # ------------------------------------------------------------- drawing
    def clear_results(self) -> None:
        """Forget the last run (a new recording)."""
        self._fused_id = 0
        for item in [*self._compare_curves, *self._arma_curves, *self._dynamic_curves.values()]:
            item.setData([], [])
        for vg1, vg2, raw in self._drift_curves:
            for item in (vg1, vg2, raw):
                item.setData([], [])
        for item in self._running_curves.values():
            item.setData([], [])
        self.allan.clear()
        self.response.clear()
        self.tradeoff.clear()

    def show_partial(self, partial: PartialFusion) -> None:
        """Draw the outputs filtered so far (called while the filters run)."""
        fused = partial.fused
        if id(fused) != self._fused_id:
            self._start_run(fused, partial.warmup_samples, partial.rate_hz)
        t = np.arange(fused.shape[0]) / partial.rate_hz
        self._draw_outputs(t, partial.vg1, partial.vg2, partial.warmup_samples)

    def show_result(self, r: FusionResult) -> None:
        """Draw a finished run on every page."""
        t = np.arange(r.samples) / r.rate_hz
        if id(r.fused) != self._fused_id:
            self._start_run(r.fused, r.warmup_samples, r.rate_hz)
        self._draw_outputs(t, r.vg1, r.vg2, r.warmup_samples)
        self._set_running("mean", r.mean, r.warmup_samples)
        self._arma_curves[0].setData(t, r.vg1)
        self._arma_curves[1].setData(t, r.arma.one_step_prediction(r.vg1))
        self.arma.setTitle(f"VG1 output and its {r.arma.message}", color=AXIS_COLOR, size="10pt")
        window = min(r.samples, r.warmup_samples + int(30 * r.rate_hz))
        self.arma.setXRange(t[r.warmup_samples], t[window - 1], padding=0.02)
        self.arma.enableAutoRange(axis="y")
        self.arma.setAutoVisible(y=True)
        self.allan.clear()
        for i, name in enumerate(r.names):
            self.allan.add_curve(name, r.allan[name], GYRO_COLORS[i % len(GYRO_COLORS)], band=False)
        self.allan.add_curve("plain mean", r.allan["mean"], MEAN_COLOR, band=False)
        self.allan.add_curve("VG1", r.allan["vg1"], VG1_COLOR, band=False)
        self.allan.add_curve("VG2", r.allan["vg2"], VG2_COLOR, band=False)
        for key in r.outputs:  # the comparison at equal bandwidth, the smoothed VGs
            label, color, _ = METHOD_STYLE.get(key, (key.replace("_", " "), "#444444", None))
            self.allan.add_curve(label, r.allan[key], color, band=False)
        self._show_dynamic(r)
        self.response.show_result(r)
        self.tradeoff.show_result(r, r.tradeoff)

    def _draw_outputs(self, t: np.ndarray, vg1: np.ndarray, vg2: np.ndarray | None, warmup: int) -> None:
        """VG1 and VG2 so far (``vg2`` None while VG1 runs) on the compare, drift and running pages."""
        for k, (key, x) in enumerate((("vg1", vg1), ("vg2", vg2))):
            if x is None:
                continue
            self._compare_curves[k].setData(t[: x.size], x)
            for curves in self._drift_curves:
                curves[k].setData(t[: x.size], x)
            self._set_running(key, x, warmup)

    def _show_dynamic(self, r: FusionResult) -> None:
        trace = None if r.dynamic is None else r.dynamic.trace
        for key, item in self._dynamic_curves.items():
            item.setData([], []) if trace is None else item.setData(trace.t, getattr(trace, key))

    def _start_run(self, fused: np.ndarray, warmup: int, rate_hz: float) -> None:
        """New data: (re)build one plot per gyro and draw the raw drift once."""
        self._fused_id = id(fused)
        n = fused.shape[1]
        if len(self._gyro_plots) != n:
            self._build_gyro_plots(n)
        t = np.arange(fused.shape[0]) / rate_hz
        for i, (vg1, vg2, raw) in enumerate(self._drift_curves):
            raw.setData(t, fused[:, i])
            vg1.setData([], [])
            vg2.setData([], [])
            self._set_running(f"gyro{i}", fused[:, i], warmup)
        for region in self._warmup_regions:
            region.setRegion((0.0, warmup / rate_hz))
        for item in [*self._compare_curves, *self._arma_curves]:
            item.setData([], [])
        for key in ("vg1", "vg2", "mean"):
            if key in self._running_curves:
                self._running_curves[key].setData([], [])

    def _build_gyro_plots(self, n: int) -> None:
        """One plot per gyro under a one-line legend of its own (a legend inside a plot hid the drift)."""
        self._drift.clear()
        self._gyro_plots, self._drift_curves, self._warmup_regions = [], [], []
        legend = pg.LegendItem(labelTextColor=AXIS_COLOR, colCount=3, frame=False)
        self._drift.addItem(legend, row=0, col=0)
        for i in range(n):
            plot = self._drift.addPlot(row=i + 1, col=0)
            styled_plot(plot, "", f"gyro{i + 1} (deg/s)", "time (s)" if i == n - 1 else "")
            plot.setTitle(None)  # no empty title rows between the plots
            plot.legend.setVisible(False)
            if i:
                plot.setXLink(self._gyro_plots[0])
            raw = curve(plot, "#b9c0c8", "gyro drift (detrended)", 1.0)
            raw.setClipToView(False)  # drawn once per run; clipping it lost the x-link master's tail
            vg1, vg2 = curve(plot, VG1_COLOR, "VG1", 1.6), curve(plot, VG2_COLOR, "VG2", 1.6)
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
        self._drift.ci.layout.setRowFixedHeight(0, LEGEND_HEIGHT)
        self._drift.ci.layout.setAlignment(legend, Qt.AlignRight)
        self._drift.ci.setSpacing(2)

    def set_names(self, names: tuple[str, ...]) -> None:
        """Label the per-gyro plots and running-1σ curves with the recording's names."""
        self._names = names
        for i, plot in enumerate(self._gyro_plots):
            if i < len(names):
                plot.setLabel("left", f"{names[i]} (deg/s)", color=AXIS_COLOR)

    def _set_running(self, key: str, x: np.ndarray, warmup: int) -> None:
        if key not in self._running_curves:
            if key.startswith("gyro"):
                i = int(key[4:])
                label = self._names[i] if i < len(self._names) else f"gyro{i + 1}"
                color, width = GYRO_COLORS[i % len(GYRO_COLORS)], 1.0
            else:
                label = {"mean": "plain mean", "vg1": "VG1", "vg2": "VG2"}[key]
                color = {"mean": MEAN_COLOR, "vg1": VG1_COLOR, "vg2": VG2_COLOR}[key]
                width = 1.8
            self._running_curves[key] = curve(self.running, color, label, width)
        k, s = running_std(x, warmup)
        self._running_curves[key].setData(k, s)
