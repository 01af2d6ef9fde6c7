"""The Fusion tab's bandwidth pages: each output's frequency response, and the trade-off plot.

- :class:`ResponsePage`: |gain| from a rate common to all gyros to each output, relative to its gain at
  DC, against frequency (log-log), with each VG's -3 dB bandwidth marked: what the filters pass.
- :class:`TradeoffPage`: the static 1-sigma of each method against its bandwidth over the sweep of
  :mod:`vgyro_gui.core.fusion.tradeoff` (computed in the background after each run, on the run's
  data as fused), with the paper's VG1 and VG2 (the run's own omega step) marked: the operator picks a
  bandwidth and reads what each method gives there.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pyqtgraph as pg
import shiboken6
from PySide6.QtCore import Qt

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.core.fusion.metrics import DOUBTFUL_STD_ERROR
from vgyro_gui.core.fusion.pipeline import FusionResult, tradeoff_sweep
from vgyro_gui.core.fusion.tradeoff import Tradeoff
from vgyro_gui.gui.widgets.palette import OUTPUT_COLOURS
from vgyro_gui.gui.workers import TaskRunner

#: characters per line of the trade-off page's title note (10 pt, the page's narrowest usual width)
TITLE_CHARS = 100
#: how each method is drawn: label, colour, pen style (the comparisons in Tol's muted olive and purple,
#: dashed: apart from the first eight gyro colours of :mod:`~vgyro_gui.gui.widgets.palette`)
METHOD_STYLE = {
    "vg1": ("VG1 (conventional)", OUTPUT_COLOURS["vg1"], Qt.SolidLine),
    "vg2": ("VG2 (ARMA)", OUTPUT_COLOURS["vg2"], Qt.SolidLine),
    "mean_lowpass": ("plain mean, low-passed", OUTPUT_COLOURS["mean"], Qt.DashLine),
    "weighted_mean_lowpass": ("weighted mean, low-passed", "#999933", Qt.DashLine),
    "full_model": ("full-model VG (Gauss-Markov)", "#AA4499", Qt.DashDotLine),
}
AXIS_COLOR = "#303030"  # as plots.AXIS_COLOR


def _pen(key: str, width: float = 1.8) -> pg.QtGui.QPen:
    _, color, style = METHOD_STYLE[key]
    return pg.mkPen(color, width=width, style=style)


class ResponsePage:
    """|H(f)| / |H(0)| of each output of a run, drawn on ``plot`` (a styled, log-log plot item)."""

    def __init__(self, plot: pg.PlotItem) -> None:
        self.plot = plot
        self.curves: dict[str, pg.PlotDataItem] = {}

    def clear(self) -> None:
        """Forget the last run."""
        self.plot.clear()
        self.curves = {}

    def show_result(self, r: FusionResult, responses: tuple[np.ndarray, dict[str, np.ndarray]]) -> None:
        """Draw ``responses`` (``(f [Hz], {output: gain relative to DC})``: ``run_drawing.response_curves``
        of ``r``, computed in the fusion's worker), a marker at each VG's bandwidth."""
        self.plot.clear()
        self.curves = {}
        freqs, gains = responses
        for key, gain in gains.items():
            if key == "weighted_mean_lowpass":  # the same low-pass as the plain mean's
                continue
            label = METHOD_STYLE[key][0] if key != "mean_lowpass" else "means, low-passed"
            self.curves[key] = self.plot.plot(freqs, gain, pen=_pen(key), name=label)
        marker = pg.mkPen("#999999", style=Qt.DashLine)
        for hz in (r.vg1_bandwidth_hz, r.vg2_bandwidth_hz):
            self.plot.addItem(pg.InfiniteLine(np.log10(hz), angle=90, pen=marker))
        half_power = pg.mkPen("#bbbbbb", style=Qt.DotLine)
        self.plot.addItem(pg.InfiniteLine(np.log10(2**-0.5), angle=0, pen=half_power))
        self.plot.setTitle(
            f"Frequency response from a common rate: VG1 {r.vg1_bandwidth_hz:.3g} Hz, VG2 "
            f"{r.vg2_bandwidth_hz:.3g} Hz at -3 dB",
            color=AXIS_COLOR,
            size="10pt",
        )


class TradeoffPage:
    """1-sigma against bandwidth per method over the sweep, the paper's VG1 and VG2 marked, drawn on
    ``plot`` (a styled, log-log plot item). The sweep runs in the background after each run (its own
    :class:`~vgyro_gui.gui.workers.TaskRunner`; a new run supersedes it), its progress in the title.
    The 1-sigma show in the display unit of :meth:`set_units` (the sweep stays in deg/s)."""

    def __init__(self, plot: pg.PlotItem) -> None:
        self.plot = plot
        self.curves: dict[str, pg.PlotDataItem] = {}
        self.marks: dict[str, tuple[float, float]] = {}
        self.runner = TaskRunner(plot.scene())  # dies with the page's view
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_sweep)
        self.runner.failed.connect(self._on_failed)
        self._run: FusionResult | None = None
        self._sweep: Tradeoff | None = None
        self.units, self._scale = "deg/s", 1.0

    def set_units(self, units: str) -> None:
        """Redraw the marks and the sweep with 1-sigma in ``units`` (a running sweep goes on)."""
        self.units, self._scale = units, rate_scale(units)
        if self._run is not None:
            self._draw_marks()
            if self._sweep is not None:
                self._draw(self._sweep)

    def clear(self) -> None:
        """Forget the last run (and stop its sweep)."""
        self.runner.cancel()
        self.plot.clear()
        self.curves, self.marks, self._run, self._sweep = {}, {}, None, None

    def shutdown(self) -> None:
        """Cancel and wait for the sweep."""
        self.runner.shutdown()

    def show_result(self, r: FusionResult, tradeoff: Tradeoff | None = None) -> None:
        """Draw the run's own VG1 and VG2 as the paper's points, and the sweep: ``tradeoff`` if given
        (or computed with the run), else computed now in the background on the run's data."""
        self._run, self._sweep = r, None
        self._draw_marks()
        tradeoff = tradeoff if tradeoff is not None else r.tradeoff
        if tradeoff is not None:
            self._draw(tradeoff)
        else:
            self._title("computing the sweep…")
            self.runner.submit(lambda progress: tradeoff_sweep(r, r.fused, progress))

    def _draw_marks(self) -> None:
        """The run's VG1 and VG2 (``marks``: bandwidth [Hz], 1-sigma [deg/s]) on a cleared plot."""
        r = self._run
        self.plot.clear()
        self.curves, self.marks = {}, {}
        for key, hz, std in (("vg1", r.vg1_bandwidth_hz, r.vg1_std), ("vg2", r.vg2_bandwidth_hz, r.vg2_std)):
            self.marks[key] = (hz, std)
            color, shown = METHOD_STYLE[key][1], std * self._scale
            name = f"paper's {key.upper()} (this run): {hz:.3g} Hz, 1σ {shown:.3g} {self.units}"
            star = {"symbol": "star", "symbolSize": 16, "symbolBrush": color, "symbolPen": AXIS_COLOR}
            self.plot.plot([hz], [shown], pen=None, name=name, **star)

    def _on_progress(self, fraction: float) -> None:
        self._title(f"computing the sweep… {fraction:.0%}")

    def _on_failed(self, message: str) -> None:
        self._title(f"no sweep: {message}")

    def _on_sweep(self, tradeoff: Tradeoff) -> None:
        if self._run is not None and shiboken6.isValid(self.plot):
            self._draw(tradeoff)

    def _draw(self, tradeoff: Tradeoff) -> None:
        self._sweep = tradeoff
        doubtful = np.isin(tradeoff.bandwidths_hz, tradeoff.doubtful_hz)
        for key, std in tradeoff.std.items():
            colour = METHOD_STYLE[key][1]
            # a doubtful 1-sigma (few independent samples at that bandwidth) is a hollow point
            self.curves[key] = self.plot.plot(
                tradeoff.bandwidths_hz, np.asarray(std) * self._scale, pen=_pen(key),
                name=METHOD_STYLE[key][0], symbol="o", symbolSize=7,
                symbolBrush=[pg.mkBrush("w" if d else colour) for d in doubtful],
                symbolPen=[pg.mkPen(colour, width=1.5) if d else pg.mkPen(None) for d in doubtful],
            )  # fmt: skip
        out_of_reach = ", ".join(f"{hz:g}" for hz in tradeoff.unreachable_hz)
        beyond = f"; {out_of_reach} Hz: no omega step reaches it with these gyros" if out_of_reach else ""
        short = ", ".join(f"{hz:g}" for hz in tradeoff.doubtful_hz)
        doubt = (
            f"; hollow, {short} Hz: the record is short for that bandwidth, the 1σ rest on few independent"
            f" samples (more than ±{DOUBTFUL_STD_ERROR:.0%})"
            if short
            else ""
        )
        self._title(f"sweep on the first {tradeoff.samples:,} samples{beyond}{doubt}")

    def _title(self, note: str) -> None:
        if self._run is None or not shiboken6.isValid(self.plot):
            return  # the page was cleared or closed while the sweep ran
        # a title wider than the view widens the plot past it (the legend went off the page): wrapped
        lines = "<br>".join(textwrap.wrap(f"({note})", TITLE_CHARS))
        title = f"Trade-off: static 1σ against bandwidth<br>{lines}"
        self.plot.setTitle(title, color=AXIS_COLOR, size="10pt")
