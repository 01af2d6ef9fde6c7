"""What the fit panel draws on an :class:`AllanPlot`: range-fit lines, the joint model over the taus it
was fitted on (dashed beyond them), every gyro's residuals, and the curves simulated from the terms;
and the warnings of the table: a slope the points reject, a term that does not dominate its range.

A slope the points reject is not always a bad reading. On a long record the Allan deviation's bands
are so narrow that a term carrying 90 % of the variance (the rest its neighbours') already bends the
curve measurably off its slope; the default ranges (:mod:`vgyro_gui.core.noise.seeding`) sit where
the term carries more of the joint model's variance than all the others together (``DOMINANT_SHARE``,
1/2; 0.8 where it can), so their line reads the term ``1/sqrt(share)`` high at most (+41 %, +12 %).
Such a departure is *explained* (:func:`explained`) when the joint fit is not rejected itself, the
term carries at least that share at both ends of the range and the line's value lies where that
reading puts it: from the joint fit's value (3 sigma below) to the joint value / sqrt(share) (3 sigma
above), sigma the larger of the two fits' (the seeding's tests hold its fits to the same interval).
An explained departure is said in the cell's tooltip, with how high the line reads; it is not marked
with a ⚠ (the demo's every Q cell was: 0.01 to 0.04 s, where N carries 10 to 32 % of the variance,
the line 11 % above the joint fit's Q). Any other rejected slope is marked.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt

from vgyro_gui.core.noise.fit import RangeFit
from vgyro_gui.core.noise.quality import P_REJECT, model_residuals
from vgyro_gui.core.noise.seeding import DOMINANT_SHARE, term_shares
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.number_text import with_sigma
from vgyro_gui.gui.allan.term_help import reading_text
from vgyro_gui.gui.widgets.allan_plot import AllanPlot

#: the dashed continuation of a range-fit line beyond its range, as a factor in tau each side
LINE_EXTENSION = 2.5
#: a range fit whose chi-square p-value is below this is flagged: the slope does not fit its points
#: (the program's one rejection level, :data:`vgyro_gui.core.noise.quality.P_REJECT`)
SLOPE_P_VALUE = P_REJECT
#: a term's contribution is drawn where it is at least this fraction of the model deviation
CONTRIBUTION_FLOOR = 0.1
RANGE_PREFIX = "range:"
JOINT_PREFIX = "joint:"
SIMULATED_PREFIX = "simulated:"


def range_note(fit: RangeFit, joint=None) -> str:
    """Tooltip of a range-fit coefficient: slope, range, points and chi-square; with the gyro's
    ``joint`` fit, what an :func:`explained` departure from the slope means for the value."""
    info = TERM_INFO[fit.term]
    note = (
        f"{fit.term.replace('_', ' ')}: slope {info.slope:+g} line over τ = {fit.tau_min:.3g} to "
        f"{fit.tau_max:.3g} s, {fit.n_points} points, χ² = {fit.chi2:.1f} for {fit.dof} dof "
        f"(p = {fit.p_value:.2g}).\n{reading_text(fit.term)}"
    )
    share = explained(fit, joint)
    if share is None:
        return note
    c = joint.terms[fit.term]
    return (
        f"{note}\nThe points leave slope {info.slope:+g} as the joint model says they should: the other "
        f"terms carry {1 - share:.0%} of the variance here, so this line reads {info.symbol} up to "
        f"{1 / math.sqrt(share) - 1:.0%} high, as it does (the joint fit says {with_sigma(c.value, c.sigma)} "
        f"{c.unit}); the sigma is scaled by √(χ²/dof)."
    )


def _rejected(fit: RangeFit) -> bool:
    return fit.n_points >= 2 and fit.p_value < SLOPE_P_VALUE


def explained(fit: RangeFit, joint) -> float | None:
    """The term's least share of the ``joint`` model's variance at the range's ends when the points
    reject the slope as that share explains (module docstring); None otherwise (not rejected, no
    joint fit, the term not identified, too small a share, or a value the share does not explain)."""
    if joint is None or joint.rejected or not _rejected(fit) or not joint.terms[fit.term].identified:
        return None
    share = float(term_shares(joint, np.array([fit.tau_min, fit.tau_max]))[fit.term].min())
    if share < DOMINANT_SHARE:
        return None
    value, c = fit.coefficient.value, joint.terms[fit.term]
    sigma = max(fit.coefficient.sigma or 0.0, c.sigma or 0.0)
    return share if c.value - 3 * sigma <= value <= c.value / math.sqrt(share) + 3 * sigma else None


def slope_warning(fit: RangeFit, joint=None) -> str | None:
    """A warning when the points reject the term's slope (chi-square p-value below :data:`SLOPE_P_VALUE`)
    and the gyro's ``joint`` fit does not explain why (:func:`explained`)."""
    if not _rejected(fit) or explained(fit, joint) is not None:
        return None
    slope = TERM_INFO[fit.term].slope
    return (
        f"the curve does not follow slope {slope:+g} over this range (χ² = {fit.chi2:.1f} for {fit.dof} "
        f"dof, p = {fit.p_value:.1g} < {SLOPE_P_VALUE:g}): another term is strong here, so this line "
        f"misreads {TERM_INFO[fit.term].symbol}; move the range to where the curve runs at slope "
        f"{slope:+g} (the sigma is scaled by √(χ²/dof))"
    )


def share_warning(fit: RangeFit, joint) -> str | None:
    """A warning when the joint model says the term does not dominate the range (less than
    ``DOMINANT_SHARE`` of its variance): a line of its slope then reads the other terms' share too
    (B read on the floor that rate random walk lifts)."""
    tau = joint.tau[(joint.tau >= fit.tau_min * (1 - 1e-9)) & (joint.tau <= fit.tau_max * (1 + 1e-9))]
    if tau.size == 0:
        return None
    share = float(np.mean(joint.contributions(tau)[fit.term] ** 2 / joint.model_adev(tau) ** 2))
    if share >= DOMINANT_SHARE:
        return None
    c = joint.terms[fit.term]
    said = f"{c.value:.4g} ± {c.sigma:.2g}" if c.identified else "not identified"
    return (
        f"the joint model puts only {share:.0%} of the variance over this range in "
        f"{TERM_INFO[fit.term].symbol}: the other terms lift the line (the joint fit says {said} {c.unit})"
    )


def draw_simulated(plot: AllanPlot, analysis, curves: list | None) -> None:
    """Overlay each gyro's Allan deviation simulated from its terms (``None`` clears)."""
    plot.remove_overlays(SIMULATED_PREFIX)
    if analysis is None or curves is None:
        return
    for k, (g, allan) in enumerate(zip(analysis.gyros, curves)):
        color = plot.curve_color(g.name)
        plot.set_overlay(
            f"{SIMULATED_PREFIX}{g.name}",
            allan.tau,
            allan.adev,
            pg.mkPen(color.lighter(130), width=2, style=Qt.DashDotLine),
            owner=g.name,
            legend="simulated from these terms" if k == 0 else None,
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


def draw_joint(plot: AllanPlot, analysis, active, colors: dict[str, str] | None = None, joints=None) -> None:
    """Draw the joint model of every gyro (solid over its fitted taus, dashed beyond), ``active``'s term
    contributions and every gyro's residuals; ``None`` clears. ``joints``: gyro -> JointFit replacing
    the analysis' (a range set by hand)."""
    plot.remove_overlays(JOINT_PREFIX)
    if analysis is None:
        plot.set_residuals([])
        plot.show_residuals(False)
        return
    joints = joints or {}
    residuals = []
    for g in analysis.gyros:
        joint = joints.get(g.name, g.joint)
        color = plot.curve_color(g.name)
        tau = np.geomspace(g.allan.tau[0], g.allan.tau[-1], 120)
        inside = (tau >= joint.tau[0]) & (tau <= joint.tau[-1])
        model = joint.model_adev(tau)
        plot.set_overlay(
            f"{JOINT_PREFIX}model:{g.name}",
            tau,
            np.where(inside, model, np.nan),
            pg.mkPen(color.darker(150), width=2.5),
            owner=g.name,
            legend="joint model (fitted taus)" if g is active else None,
        )
        # the filter tail is an expansion for taus past the filter: no dashed model below the fitted taus
        beyond = np.where(tau >= joint.tau[0], model, np.nan) if joint.output_filter.identified else model
        plot.set_overlay(
            f"{JOINT_PREFIX}beyond:{g.name}",
            tau,
            beyond,
            pg.mkPen(color.darker(150), width=1, style=Qt.DashLine),
            owner=g.name,
        )
        if plot.is_curve_visible(g.name):
            residuals.append((g.name, *model_residuals(g.allan, g.joint if joint is None else joint), color))
    joint = joints.get(active.name, active.joint)
    tau = np.geomspace(active.allan.tau[0], active.allan.tau[-1], 120)
    model = joint.model_adev(tau)
    for name, adev in joint.contributions(tau).items():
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
    plot.set_residuals(residuals)
    plot.show_residuals(True)
