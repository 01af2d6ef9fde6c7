"""A reusable log-log Allan deviation plot: curves with confidence bands, overlays, residuals, crosshair.

The widget holds no analysis state: it draws ``AllanResult`` objects (deviation in deg/s, tau in s)
and overlay lines given in the same units, and rescales all of them when the display unit changes.
An accelerometer's curves are drawn the same way from m/s^2, with an acceleration display unit
(``"m/s^2"``, ``"mg"``, ``"ug"``: :data:`~vgyro_gui.core.channel_kinds.ACCELERATION_SCALE`); the
unit chosen says which the data are.
The Allan tab draws each gyro with it; the Fusion tab draws the virtual gyroscopes against the
single gyros with the same calls::

    plot = AllanPlot()
    plot.add_curve("gyro1", allan, "#1f77b4", band=True)
    plot.add_curve("VG2", fused_allan, "#000000", band=False)
    plot.set_units("deg/s")

Interactive items (``pg.LinearRegionItem`` and friends) go on :attr:`AllanPlot.plot` in its view
coordinates, which are ``log10(tau [s])`` along x and ``log10(sigma)`` along y.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QLabel, QSizePolicy, QVBoxLayout, QWidget

from vgyro_gui.core.channel_kinds import ACCELERATION_SCALE
from vgyro_gui.core.display_units import RATE_SCALE

#: display units and their factor from deg/s (deg/s, deg/h, rad/s)
UNIT_SCALE = RATE_SCALE
#: every display unit and its factor from the data's unit: the rates' from deg/s, the
#: accelerations' (m/s^2, mg, ug) from m/s^2
DISPLAY_SCALE = {**RATE_SCALE, **ACCELERATION_SCALE}
#: how a unit reads on an axis
PRETTY_UNIT = {"m/s^2": "m/s²", "ug": "µg"}


def pretty_unit(unit: str) -> str:
    """``unit`` as an axis label writes it (m/s², µg; the others as they are)."""
    return PRETTY_UNIT.get(unit, unit)


#: the attribute that marks an item as interaction state, hidden in exports (:func:`export_ready`)
TRANSIENT = "vgyro_transient"
_BAND_ALPHA = 45


@dataclass
class _Curve:
    """One drawn deviation curve: its data in deg/s and the items showing it."""

    tau: np.ndarray
    adev: np.ndarray
    lo: np.ndarray | None
    hi: np.ndarray | None
    color: QColor
    width: float
    item: pg.PlotDataItem
    band: pg.FillBetweenItem | None
    dash: tuple[float, ...] | None = None
    symbols: bool = True

    def drawn_as(
        self, color: QColor, width: float, dash: tuple[float, ...] | None, symbols: bool, band: bool
    ) -> bool:
        """Whether these items already draw a curve of this style (its data can be set in place)."""
        return (color, width, dash, symbols, band) == (
            self.color, self.width, self.dash, self.symbols, self.band is not None
        )  # fmt: skip


@dataclass
class _Overlay:
    """A line drawn over the curves (reference line, model, contribution), data in deg/s."""

    tau: np.ndarray
    adev: np.ndarray
    owner: str | None
    item: pg.PlotDataItem


class LogAxis(pg.AxisItem):
    """A log axis labelled 0.01, 0.1, 1, 10, ...: minor ticks get labels only when under 1.5 decades show."""

    def logTickStrings(self, values, scale, spacing):  # noqa: N802 - pyqtgraph API
        span = abs(self.range[1] - self.range[0])
        return [
            f"{10.0**v * scale:g}" if abs(v - round(v)) < 1e-6 or span < 1.5 else ""
            for v in np.asarray(values, float)
        ]


@contextmanager
def export_ready(scene) -> Iterator[None]:
    """Hide the interaction items of ``scene`` (a crosshair: items with :data:`TRANSIENT` set) while
    the block renders it to a file; each is shown again afterwards as it was."""
    hidden = [item for item in scene.items() if getattr(item, TRANSIENT, False) and item.isVisible()]
    for item in hidden:
        item.hide()
    try:
        yield
    finally:
        for item in hidden:
            item.show()


def _positive(values: np.ndarray | None) -> np.ndarray | None:
    return None if values is None else np.where(np.isfinite(values) & (values > 0), values, np.nan)


class AllanPlot(QWidget):
    """Log-log Allan deviation against tau with bands, legend, grid, crosshair and a residual strip.

    Signals
    -------
    cursor_moved(tau_s, sigma) : the crosshair position, sigma in the display unit.
    """

    cursor_moved = Signal(float, float)

    def __init__(
        self, parent: QWidget | None = None, units: str = "deg/h", legend_share: float | None = None
    ) -> None:
        """``legend_share``: the legend shows only while it is at most this share of the plot's height
        (an array board's 24 entries covered the curves; where the view names its
        curves elsewhere, as the Allan tab's coloured Show boxes do); None: always."""
        super().__init__(parent)
        self.graphics = pg.GraphicsLayoutWidget()
        self.graphics.setBackground("w")
        self.plot: pg.PlotItem = self.graphics.addPlot(
            row=0, col=0, axisItems={"left": LogAxis("left"), "bottom": LogAxis("bottom")}
        )
        self.residual_plot = pg.PlotItem(axisItems={"bottom": LogAxis("bottom")})
        for plot in (self.plot, self.residual_plot):
            self._style(plot)
            plot.getAxis("left").setWidth(64)
        self.plot.setLogMode(x=True, y=True)
        self.residual_plot.setLogMode(x=True, y=False)
        self.residual_plot.setXLink(self.plot)
        self.residual_plot.setLabel("left", "residual [%]")
        self.residual_plot.setLabel("bottom", "averaging time τ [s]")
        self.residual_plot.addItem(pg.InfiniteLine(0.0, angle=0, pen=pg.mkPen("#555555", width=1)))
        # the lower left corner: an Allan deviation falls from its shortest tau and rises, if at all,
        # at its longest, so the corner under its start is the one no curve runs through
        self.legend = self.plot.addLegend(
            offset=(10, -10), labelTextColor="k", brush=(255, 255, 255, 225), pen="#c8c8c8"
        )
        self.legend.setZValue(100)  # its white ground over the curves and overlays, not under them
        self._legend_share = legend_share
        if legend_share is not None:
            self.plot.getViewBox().sigResized.connect(self._fit_legend)
        self._residual_items: list[pg.GraphicsObject] = []
        self.show_residuals(False)

        cross_pen = pg.mkPen("#888888", width=1, style=Qt.DashLine)
        self._vline = pg.InfiniteLine(angle=90, movable=False, pen=cross_pen)
        self._hline = pg.InfiniteLine(angle=0, movable=False, pen=cross_pen)
        for line in (self._vline, self._hline):
            line.setZValue(50)
            setattr(line, TRANSIENT, True)
            self.plot.addItem(line, ignoreBounds=True)
            line.hide()
        self.readout = QLabel("Move the mouse over the plot to read τ and σ")
        self.readout.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.readout.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)
        self._mouse_proxy = pg.SignalProxy(
            self.graphics.scene().sigMouseMoved, rateLimit=30, slot=self._mouse
        )

        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.graphics, 1)
        layout.addWidget(self.readout)
        self._curves: dict[str, _Curve] = {}
        self._overlays: dict[str, _Overlay] = {}
        self._cursor: tuple[float, float] | None = None  # crosshair (tau [s], sigma [deg/s])
        self.units = units
        self.set_units(units)

    @staticmethod
    def _style(plot: pg.PlotItem) -> None:
        for name in ("left", "bottom", "top", "right"):
            axis = plot.getAxis(name)
            axis.setPen(pg.mkPen("#333333"))
            axis.setTextPen(pg.mkPen("#222222"))
            axis.enableAutoSIPrefix(False)  # a "(x0.001)" on a log axis read as a factor-1000 error
        plot.showGrid(x=True, y=True, alpha=0.25)
        plot.getViewBox().setMenuEnabled(True)

    # ------------------------------------------------------------------ curves
    def add_curve(
        self,
        name: str,
        allan,
        color,
        band: bool = True,
        width: float = 2.0,
        dash: tuple[float, ...] | None = None,
        symbols: bool = True,
    ) -> None:
        """Draw (or replace) the curve ``name`` from an ``AllanResult`` of a rate in deg/s.

        Parameters
        ----------
        name : legend text and key for the other calls.
        allan : an ``AllanResult`` (tau in s, adev and the bounds ``lo``/``hi`` in deg/s).
        color : any pyqtgraph colour (``"#1f77b4"``, ``(r, g, b)``, ``QColor``).
        band : draw the 68.3 % confidence band (when the result has bounds).
        width : line width in pixels.
        dash : the line's dash pattern (dash and gap lengths in line widths; None: solid), as the
            comparison draws each gyro column.
        symbols : a dot at each tau (off where many curves would hide each other's dashes).

        A curve of that name already drawn in the same style keeps its items and takes the new data
        (the live analyses redraw 24 gyros every few seconds: new items cost the GUI thread 10-17 ms of CPU a
        curve); either way the overlays it owned go.
        """
        qcolor = pg.mkColor(color)
        tau = np.asarray(allan.tau, dtype=float)
        adev = _positive(np.asarray(allan.adev, dtype=float))
        lo, hi = (_positive(allan.lo), _positive(allan.hi)) if band and allan.lo is not None else (None, None)
        drawn = self._curves.get(name)
        if drawn is not None and drawn.drawn_as(qcolor, width, dash, symbols, lo is not None):
            self._remove_overlays_of(name)
            drawn.tau, drawn.adev, drawn.lo, drawn.hi = tau, adev, lo, hi
            self._redraw_curve(name)
            return
        self.remove_curve(name)
        item = pg.PlotDataItem(
            name=name,
            pen=pg.mkPen(qcolor, width=width, dash=dash),
            symbol="o" if symbols else None,
            symbolSize=5,
            symbolPen=pg.mkPen(qcolor),
            symbolBrush=pg.mkBrush(qcolor),
        )
        self.plot.addItem(item)
        fill = None
        if lo is not None:
            band_color = QColor(qcolor)
            band_color.setAlpha(_BAND_ALPHA)
            fill = pg.FillBetweenItem(pg.PlotCurveItem(), pg.PlotCurveItem(), brush=pg.mkBrush(band_color))
            fill.setZValue(-5)
            self.plot.addItem(fill)
        self._curves[name] = _Curve(tau, adev, lo, hi, qcolor, width, item, fill, dash, symbols)
        self._redraw_curve(name)
        self._fit_legend()

    def _fit_legend(self, *_args: object) -> None:
        """Show or hide the legend by ``legend_share``: at a resize and whenever a named item comes or
        goes (the legend's own geometry signal would loop through pyqtgraph's anchoring)."""
        share = self._legend_share
        if share is not None:
            fits = self.legend.boundingRect().height() <= share * self.plot.getViewBox().height()
            if fits != self.legend.isVisible():  # showing it changes its geometry: no loop
                self.legend.setVisible(fits)

    def remove_curve(self, name: str) -> None:
        """Remove the curve ``name`` and the overlays it owns (no error when absent)."""
        curve = self._curves.pop(name, None)
        if curve is None:
            return
        self.plot.removeItem(curve.item)
        if curve.band is not None:
            self.plot.removeItem(curve.band)
        self._remove_overlays_of(name)
        self._fit_legend()

    def _remove_overlays_of(self, name: str) -> None:
        for key in [k for k, o in self._overlays.items() if o.owner == name]:
            self.remove_overlay(key)

    def clear(self) -> None:
        """Remove every curve, overlay and residual."""
        for name in list(self._curves):
            self.remove_curve(name)
        for key in list(self._overlays):
            self.remove_overlay(key)
        self.set_residuals([])

    def curve_names(self) -> list[str]:
        """Names of the curves drawn, in the order they were added."""
        return list(self._curves)

    def curve_item(self, name: str) -> pg.PlotDataItem:
        """The plot item drawing ``name`` (for tests and styling)."""
        return self._curves[name].item

    def curve_color(self, name: str) -> QColor:
        """The colour ``name`` is drawn in."""
        return QColor(self._curves[name].color)

    def set_curve_visible(self, name: str, visible: bool) -> None:
        """Show or hide a curve with its band and the overlays it owns."""
        curve = self._curves[name]
        curve.item.setVisible(visible)
        if curve.band is not None:
            curve.band.setVisible(visible)
        for overlay in self._overlays.values():
            if overlay.owner == name:
                overlay.item.setVisible(visible)

    def is_curve_visible(self, name: str) -> bool:
        return self._curves[name].item.isVisible()

    def set_highlight(self, name: str | None) -> None:
        """Draw ``name`` thicker than the other curves (``None``: all at their own width)."""
        for key, curve in self._curves.items():
            width = curve.width * (1.3 if key == name else 1.0)
            curve.item.setPen(pg.mkPen(curve.color, width=width, dash=curve.dash))

    # ---------------------------------------------------------------- overlays
    def set_overlay(
        self,
        key: str,
        tau: np.ndarray,
        adev_deg_s: np.ndarray,
        pen,
        owner: str | None = None,
        legend: str | None = None,
    ) -> None:
        """Draw (or replace) a line through ``(tau [s], adev [deg/s])``; it follows the unit and ``owner``."""
        self.remove_overlay(key)
        item = pg.PlotDataItem(name=legend, pen=pen, connect="finite")
        item.setZValue(20)
        self.plot.addItem(item)
        self._overlays[key] = _Overlay(
            np.asarray(tau, float), _positive(np.asarray(adev_deg_s, float)), owner, item
        )
        self._redraw_overlay(key)
        if owner is not None and owner in self._curves:
            item.setVisible(self.is_curve_visible(owner))
        if legend is not None:
            self._fit_legend()

    def set_overlay_z(self, key: str, z: float) -> None:
        """Stack an overlay: curves are at 0, bands at -5, overlays at 20 unless set here."""
        self._overlays[key].item.setZValue(z)

    def remove_overlay(self, key: str) -> None:
        overlay = self._overlays.pop(key, None)
        if overlay is not None:
            self.plot.removeItem(overlay.item)
            if overlay.item.name() is not None:
                self._fit_legend()

    def remove_overlays(self, prefix: str) -> None:
        """Remove the overlays whose key starts with ``prefix``."""
        for key in [k for k in self._overlays if k.startswith(prefix)]:
            self.remove_overlay(key)

    def overlay_data(self, key: str) -> tuple[np.ndarray, np.ndarray]:
        """``(tau [s], adev [deg/s])`` of an overlay."""
        overlay = self._overlays[key]
        return overlay.tau, overlay.adev

    def overlay_keys(self) -> list[str]:
        return list(self._overlays)

    # --------------------------------------------------------------- residuals
    def show_residuals(self, visible: bool) -> None:
        """Show or hide the residual strip under the main plot (a quarter of the height)."""
        shown = self.residual_plot.scene() is not None
        if visible and not shown:
            self.graphics.addItem(self.residual_plot, row=1, col=0)
            self.graphics.ci.layout.setRowStretchFactor(0, 3)
            self.graphics.ci.layout.setRowStretchFactor(1, 1)
        elif shown and not visible:
            self.graphics.removeItem(self.residual_plot)
        self.plot.setLabel("bottom", "" if visible else "averaging time τ [s]")
        self.plot.getAxis("bottom").setStyle(showValues=not visible)

    def set_residuals(
        self, series: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray, object]]
    ) -> None:
        """Draw residuals ``(name, tau [s], value [%], lo [%], hi [%], color)``; an empty list clears."""
        for item in self._residual_items:
            self.residual_plot.removeItem(item)
        self._residual_items = []
        for _name, tau, value, lo, hi, color in series:
            ok = np.isfinite(value)
            x = np.log10(tau[ok])
            bars = pg.ErrorBarItem(
                x=x,
                y=value[ok],
                top=hi[ok] - value[ok],
                bottom=value[ok] - lo[ok],
                beam=0.02,
                pen=pg.mkPen(color),
            )
            dots = pg.PlotDataItem(tau[ok], value[ok], pen=None, symbol="o", symbolSize=5, symbolBrush=color)
            for item in (bars, dots):
                self.residual_plot.addItem(item)
                self._residual_items.append(item)

    # ------------------------------------------------------------------- units
    @property
    def scale(self) -> float:
        """Factor from the data's unit (deg/s, or m/s^2 for an acceleration unit) to the display unit."""
        return DISPLAY_SCALE[self.units]

    def set_units(self, units: str) -> None:
        """Display the deviation in ``"deg/h"``, ``"deg/s"`` or ``"rad/s"`` (data in deg/s), or in
        ``"m/s^2"``, ``"mg"`` or ``"ug"`` (data in m/s^2): curves, bands, overlays, the crosshair and
        its read-out follow."""
        if units not in DISPLAY_SCALE:
            raise ValueError(f"unknown unit {units!r}: use one of {', '.join(DISPLAY_SCALE)}")
        self.units = units
        self.plot.setLabel("left", f"Allan deviation σ(τ) [{pretty_unit(units)}]")
        for name in self._curves:
            self._redraw_curve(name)
        for key in self._overlays:
            self._redraw_overlay(key)
        if self._cursor is not None:
            tau_s, sigma_deg_s = self._cursor
            self.move_crosshair(tau_s, sigma_deg_s * self.scale)

    def _redraw_curve(self, name: str) -> None:
        c = self._curves[name]
        c.item.setData(c.tau, c.adev * self.scale)
        if c.band is not None:
            ok = np.isfinite(c.lo) & np.isfinite(c.hi)
            x = np.log10(c.tau[ok])
            c.band.curves[0].setData(x, np.log10(c.lo[ok] * self.scale))
            c.band.curves[1].setData(x, np.log10(c.hi[ok] * self.scale))

    def _redraw_overlay(self, key: str) -> None:
        o = self._overlays[key]
        o.item.setData(o.tau, o.adev * self.scale)

    # --------------------------------------------------------------- crosshair
    def _mouse(self, event) -> None:
        pos = event[0]
        if not self.plot.sceneBoundingRect().contains(pos):
            return
        point = self.plot.getViewBox().mapSceneToView(pos)
        self.move_crosshair(10.0 ** point.x(), 10.0 ** point.y())

    def move_crosshair(self, tau_s: float, sigma: float) -> None:
        """Put the crosshair at ``tau_s`` [s], ``sigma`` [display unit] and update the read-out."""
        self._cursor = (tau_s, sigma / self.scale)
        self._vline.setPos(QPointF(np.log10(tau_s), 0))
        self._hline.setPos(QPointF(0, np.log10(sigma)))
        self._vline.show()
        self._hline.show()
        self.readout.setText(self.readout_text(tau_s, sigma))
        self.cursor_moved.emit(tau_s, sigma)

    def readout_text(self, tau_s: float, sigma: float) -> str:
        """'τ = ... s   σ = ... unit   |   each visible curve interpolated (log-log) at tau_s'."""
        parts = [f"τ = {tau_s:.4g} s    σ = {sigma:.4g} {pretty_unit(self.units)}"]
        values = []
        for name, c in self._curves.items():
            ok = np.isfinite(c.adev)
            if not c.item.isVisible() or ok.sum() < 2 or not c.tau[ok][0] <= tau_s <= c.tau[ok][-1]:
                continue
            at = np.exp(np.interp(np.log(tau_s), np.log(c.tau[ok]), np.log(c.adev[ok])))
            values.append(f"{name} {at * self.scale:.4g}")
        if values:
            parts.append("    ".join(values))
        return "    |    ".join(parts)
