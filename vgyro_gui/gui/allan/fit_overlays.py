"""What the fit panel draws on an :class:`AllanPlot`: range-fit lines, the joint model, its residuals."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import scipy.stats
from PySide6.QtCore import Qt

from vgyro_gui.core.noise.fit import RangeFit
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.gui.widgets.allan_plot import AllanPlot

#: the dashed continuation of a range-fit line beyond its range, as a factor in tau each side
LINE_EXTENSION = 2.5
#: a range fit whose chi-square p-value is below this is flagged: the slope does not fit its points
SLOPE_P_VALUE = 0.01
#: a term's contribution is drawn where it is at least this fraction of the model deviation
CONTRIBUTION_FLOOR = 0.1
RANGE_PREFIX = "range:"
JOINT_PREFIX = "joint:"


def range_note(fit: RangeFit) -> str:
    """Tooltip of a range-fit coefficient: slope, range, points and chi-square."""
    info = TERM_INFO[fit.term]
    return (
        f"{fit.term.replace('_', ' ')}: slope {info.slope:+g} line over τ = {fit.tau_min:.3g} to "
        f"{fit.tau_max:.3g} s, {fit.n_points} points, χ² = {fit.chi2:.1f} (about {fit.n_points - 1} "
        f"if the slope fits), read at τ = {info.read_tau_s:.3g} s"
    )


def slope_warning(fit: RangeFit) -> str | None:
    """A warning when the points reject the term's slope (chi-square p-value below :data:`SLOPE_P_VALUE`)."""
    if fit.n_points < 2:
        return None
    p = float(scipy.stats.chi2.sf(fit.chi2, fit.n_points - 1))
    if p >= SLOPE_P_VALUE:
        return None
    return (
        f"the points do not follow slope {TERM_INFO[fit.term].slope:+g} over this range "
        f"(χ² = {fit.chi2:.1f} for {fit.n_points - 1} dof, p = {p:.1g}): another term contributes here"
    )


def draw_range_lines(plot: AllanPlot, owner: str, fits: list[RangeFit], colors: dict[str, str]) -> None:
    """Replace the range-fit lines: solid over each fit's range, dashed a little beyond it."""
    plot.remove_overlays(RANGE_PREFIX)
    for fit in fits:
        slope = TERM_INFO[fit.term].slope
        inner = np.array([fit.tau_min, fit.tau_max])
        outer = np.geomspace(fit.tau_min / LINE_EXTENSION, fit.tau_max * LINE_EXTENSION, 2)
        color = pg.mkColor(colors[fit.term])
        stripe = pg.mkColor(colors[fit.term])
        stripe.setAlpha(150)
        plot.set_overlay(
            f"{RANGE_PREFIX}{fit.term}:outer",
            outer,
            fit.level * outer**slope,
            pg.mkPen(color.darker(150), width=1.5, style=Qt.DashLine),
            owner=owner,
        )
        # a wide translucent stripe under the data: the curve visibly runs inside it where the slope holds
        plot.set_overlay(
            f"{RANGE_PREFIX}{fit.term}",
            inner,
            fit.level * inner**slope,
            pg.mkPen(stripe, width=7),
            owner=owner,
        )
        plot.set_overlay_z(f"{RANGE_PREFIX}{fit.term}", -1)


def model_residuals(gyro) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(tau [s], residual, lo, hi)`` of a gyro's deviation against its joint model, in % of the model."""
    allan = gyro.allan
    model = gyro.joint.model_adev(allan.tau)
    with np.errstate(divide="ignore", invalid="ignore"):
        return tuple(
            [allan.tau]
            + [100.0 * (np.asarray(v, float) / model - 1.0) for v in (allan.adev, allan.lo, allan.hi)]
        )


def draw_joint(plot: AllanPlot, analysis, active, colors: dict[str, str] | None = None) -> None:
    """Draw the joint model of every gyro, ``active``'s term contributions and residuals; ``None`` clears."""
    plot.remove_overlays(JOINT_PREFIX)
    if analysis is None:
        plot.set_residuals([])
        plot.show_residuals(False)
        return
    for g in analysis.gyros:
        tau = np.geomspace(g.allan.tau[0], g.allan.tau[-1], 120)
        color = plot.curve_color(g.name)
        plot.set_overlay(
            f"{JOINT_PREFIX}model:{g.name}",
            tau,
            g.joint.model_adev(tau),
            pg.mkPen(color.darker(150), width=2, style=Qt.DashLine),
            owner=g.name,
            legend="joint model" if g is active else None,
        )
    tau = np.geomspace(active.allan.tau[0], active.allan.tau[-1], 120)
    model = active.joint.model_adev(tau)
    for name, adev in active.joint.contributions(tau).items():
        near = adev >= CONTRIBUTION_FLOOR * model  # drawn where it matters, not decades below the data
        if np.any(near & (adev > 0)):
            plot.set_overlay(
                f"{JOINT_PREFIX}term:{name}",
                tau,
                np.where(near, adev, np.nan),
                pg.mkPen(colors[name], width=1.5, style=Qt.DotLine),
                owner=active.name,
                legend=f"{TERM_INFO[name].symbol} contribution",
            )
    plot.set_residuals([(active.name, *model_residuals(active), plot.curve_color(active.name))])
    plot.show_residuals(True)
