"""Where each term's slope-fit range starts for one gyro's analysis (the Allan tab's regions, and the
terms the workspace publishes before anyone moves a region), always from the data.

A term gets its widest suggested segment (:func:`~vgyro_gui.core.noise.segments.suggest_segments`:
where the local slope matches the term's within its confidence), enabled, with the analysis' own
range fit over it. A term without one gets :func:`closest_window`, not enabled (nothing is fitted
there until the user ticks it): past the joint fit's bandwidth cut, where the joint model says the
term dominates most, else where the local slopes come closest to its slope. The fit's warnings then
say how well the slope holds there.
"""

from __future__ import annotations

import math

import numpy as np

from vgyro_gui.core.noise.fit import RangeFit
from vgyro_gui.core.noise.segments import MIN_PAIRS, TauRange, local_slopes
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS


def best_suggestions(gyro) -> dict[str, tuple[TauRange, RangeFit]]:
    """The widest (in log tau) suggested segment of each term, with the analysis' fit over it."""
    best: dict[str, tuple[TauRange, RangeFit]] = {}
    for segment, fit in zip(gyro.segments, gyro.range_fits):
        span = math.log(segment.tau_max / segment.tau_min)
        old = best.get(segment.term)
        if old is None or span > math.log(old[0].tau_max / old[0].tau_min):
            best[segment.term] = (segment, fit)
    return best


def closest_window(allan, term: str, tau_min: float | None = None, joint=None) -> TauRange | None:
    """:data:`MIN_PAIRS` neighbouring pairs of points (from ``tau_min`` [s]) for ``term``; not enabled.

    Where the joint model ``joint`` identifies the term: the window where its smallest share of the
    model's variance is largest (where it dominates most). Otherwise: the window whose local slopes
    come closest to the term's (largest absolute difference; in sigmas the long taus, being the least
    certain, would always win). None: too few points.
    """
    idx, slopes, _ = local_slopes(allan)
    starts = [
        k
        for k in range(slopes.size - MIN_PAIRS + 1)
        if tau_min is None or allan.tau[idx[k]] >= tau_min * (1 - 1e-9)
    ]
    if not starts:
        return None
    tau = allan.tau[idx]
    if joint is not None and joint.terms[term].identified:
        with np.errstate(invalid="ignore"):
            share = np.nan_to_num(joint.contributions(tau)[term] ** 2 / joint.model_adev(tau) ** 2)
        k = max(starts, key=lambda s: float(np.min(share[s : s + MIN_PAIRS + 1])))
    else:
        gap = np.abs(slopes - TERM_INFO[term].slope)
        k = min(starts, key=lambda s: float(np.max(gap[s : s + MIN_PAIRS])))
    return TauRange(term, float(tau[k]), float(tau[k + MIN_PAIRS]), False)


def seeded_ranges(gyro) -> tuple[dict[str, TauRange], dict[str, RangeFit]]:
    """Each term's starting range for a ``GyroAnalysis``: its widest suggestion (enabled, with the
    analysis' own fit), else :func:`closest_window` (not enabled)."""
    best = best_suggestions(gyro)
    joint = gyro.joint
    cut = None if joint.cut is None else joint.cut.tau_s
    ranges = {}
    for t in TERMS:
        if t in best:
            ranges[t] = best[t][0]
        else:
            window = closest_window(gyro.allan, t, cut, joint) or closest_window(gyro.allan, t)
            tau = gyro.allan.tau
            ranges[t] = window or TauRange(t, float(tau[0]), float(tau[-1]), False)
    return ranges, {t: fit for t, (_, fit) in best.items()}
