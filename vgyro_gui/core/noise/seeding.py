"""Where each term's slope-fit range starts for one gyro's analysis (the Allan tab's regions, the
terms the workspace publishes before anyone moves a region, and ``vgyro analyze``'s range fits),
always from the data.

The ranges follow the joint fit (:mod:`vgyro_gui.core.noise.fit`), which sees every term at once:
a single-slope fit over a tau range reads the whole Allan variance there as its one term, so it is
biased by ``1/sqrt(share)`` where the term carries ``share`` of the variance. The local slope alone
cannot place it: between angle random walk (-1/2) and rate random walk (+1/2) the curve's slope is
0 at its minimum whatever share bias instability has there, and on a long record the slope's
confidence band is so narrow that a term mixed with its neighbours is never "pure" (a simulated
2.5 h record at the paper's levels gave no N, and B = 22.7 for a true 10.3 where K already rose).

For each term the joint fit identifies (:func:`dominant_segments`):

- the taus where its share of the joint model's variance is at least :data:`CLEAR_SHARE` (0.8: the
  range fit then reads it within 1/sqrt(0.8) = +12 %, and the local slope is within 0.1 of its own
  against a neighbour half a slope away), the longest run of them with :data:`MIN_PAIRS` pairs or
  more;
- else the :data:`MIN_PAIRS` pairs where its smallest share is largest, if that share is at least
  :data:`DOMINANT_SHARE` (1/2: the term carries more than all the others together, so the fit is
  within +41 % at worst; bias instability between N and K is the usual case: at the paper's levels
  it peaks at 0.69 of the variance, and its fit at the minimum reads about 1.2 B, as IEEE Std 952's
  reading of the flat part does);
- else nothing: the term is not enabled.

Every range starts past the joint fit's bandwidth cut. A term without a range gets
:func:`closest_window`, not enabled (nothing is fitted there until the user ticks it). A term the
joint fit does not identify (only a bound) gets no enabled range: no single-slope fit would see
what the joint fit of every term could not.
"""

from __future__ import annotations

import math

import numpy as np

from vgyro_gui.core.noise.fit import RangeFit
from vgyro_gui.core.noise.quality import longest_run
from vgyro_gui.core.noise.segments import MIN_PAIRS, TauRange, local_slopes
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS

#: share of the model's Allan variance above which a term's range fit reads it within 12 %
CLEAR_SHARE = 0.8
#: least share of the model's Allan variance of a term whose range is enabled (it dominates)
DOMINANT_SHARE = 0.5


def best_suggestions(gyro) -> dict[str, tuple[TauRange, RangeFit]]:
    """The widest (in log tau) suggested segment of each term, with the analysis' fit over it."""
    best: dict[str, tuple[TauRange, RangeFit]] = {}
    for segment, fit in zip(gyro.segments, gyro.range_fits):
        span = math.log(segment.tau_max / segment.tau_min)
        old = best.get(segment.term)
        if old is None or span > math.log(old[0].tau_max / old[0].tau_min):
            best[segment.term] = (segment, fit)
    return best


def term_shares(joint, tau: np.ndarray) -> dict[str, np.ndarray]:
    """Each term's share of the joint model's Allan variance at ``tau`` [s] (0 where none); the
    model's tones count in the whole (a tone's bump is no term's slope)."""
    parts = {name: adev**2 for name, adev in joint.contributions(tau).items()}
    total = sum(parts.values()) + sum(adev**2 for adev in joint.tone_contributions(tau))
    with np.errstate(invalid="ignore", divide="ignore"):
        return {name: np.nan_to_num(part / total) for name, part in parts.items()}


def _starts(allan, idx: np.ndarray, count: int, tau_min: float | None) -> list[int]:
    """Indices k into ``idx`` where a window of ``count`` pairs may start (from ``tau_min`` [s])."""
    return [
        k for k in range(idx.size - count) if tau_min is None or allan.tau[idx[k]] >= tau_min * (1 - 1e-9)
    ]


def _best_window(share: np.ndarray, starts: list[int]) -> int:
    """The start of the :data:`MIN_PAIRS` pairs whose smallest ``share`` is largest."""
    return max(starts, key=lambda s: float(np.min(share[s : s + MIN_PAIRS + 1])))


def dominant_segments(allan, joint, tau_min: float | None = None) -> list[TauRange]:
    """The enabled range of each term the joint fit ``joint`` identifies, in tau order (module
    docstring: where it carries at least :data:`CLEAR_SHARE` of the variance, else the window where
    it dominates most if it carries at least :data:`DOMINANT_SHARE` there).

    Parameters
    ----------
    allan : the ``AllanResult`` the ranges are on (any grid, with confidence intervals).
    joint : the gyro's ``JointFit``.
    tau_min : only taus from this one [s] (the joint fit's bandwidth cut).
    """
    idx, _, _ = local_slopes(allan)
    tau = allan.tau[idx]
    starts = _starts(allan, idx, MIN_PAIRS, tau_min)
    if not starts:
        return []
    first = starts[0]
    shares = term_shares(joint, tau)
    segments = []
    for name in TERMS:
        if not joint.terms[name].identified:
            continue
        share = shares[name]
        run = longest_run(share[first:] >= CLEAR_SHARE)
        if run is not None and run[1] - run[0] >= MIN_PAIRS:
            lo, hi = first + run[0], first + run[1]
        else:
            lo = _best_window(share, starts)
            hi = lo + MIN_PAIRS
            if np.min(share[lo : hi + 1]) < DOMINANT_SHARE:
                continue
        segments.append(TauRange(name, float(tau[lo]), float(tau[hi])))
    return sorted(segments, key=lambda s: s.tau_min)


def closest_window(allan, term: str, tau_min: float | None = None, joint=None) -> TauRange | None:
    """:data:`MIN_PAIRS` neighbouring pairs of points (from ``tau_min`` [s]) for ``term``; not enabled.

    Where the joint model ``joint`` identifies the term: the window where its smallest share of the
    model's variance is largest (where it dominates most). Otherwise: the window whose local slopes
    come closest to the term's (largest absolute difference; in sigmas the long taus, being the least
    certain, would always win). None: too few points.
    """
    idx, slopes, _ = local_slopes(allan)
    starts = _starts(allan, idx, MIN_PAIRS, tau_min)
    if not starts:
        return None
    tau = allan.tau[idx]
    if joint is not None and joint.terms[term].identified:
        k = _best_window(term_shares(joint, tau)[term], starts)
    else:
        gap = np.abs(slopes - TERM_INFO[term].slope)
        k = min(starts, key=lambda s: float(np.max(gap[s : s + MIN_PAIRS])))
    return TauRange(term, float(tau[k]), float(tau[k + MIN_PAIRS]), False)


def seeded_ranges(gyro) -> tuple[dict[str, TauRange], dict[str, RangeFit]]:
    """Each term's starting range for a ``GyroAnalysis``: its widest segment (enabled, with the
    analysis' own fit; the analysis takes them from :func:`dominant_segments`), else
    :func:`closest_window` (not enabled)."""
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
