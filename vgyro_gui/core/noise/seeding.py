"""Where each term's slope-fit range starts for one gyro's analysis (the Allan tab's regions, and the
terms the workspace publishes before anyone moves a region).

A term gets its widest suggested segment (:func:`~vgyro_gui.core.noise.segments.suggest_segments`,
enabled, with the analysis' own range fit over it); a term without a suggestion gets a fixed share of
the gyro's log-tau span, not enabled (nothing is fitted there until the user ticks it).
"""

from __future__ import annotations

import math

from vgyro_gui.core.noise.fit import RangeFit
from vgyro_gui.core.noise.segments import TauRange
from vgyro_gui.core.noise.terms import TERMS

#: where a term's range goes when it has no suggestion: fractions of the log-tau span
DEFAULT_SPAN = {
    "quantization": (0.0, 0.2),
    "angle_random_walk": (0.1, 0.4),
    "bias_instability": (0.4, 0.7),
    "rate_random_walk": (0.65, 0.9),
    "rate_ramp": (0.8, 1.0),
}


def best_suggestions(gyro) -> dict[str, tuple[TauRange, RangeFit]]:
    """The widest (in log tau) suggested segment of each term, with the analysis' fit over it."""
    best: dict[str, tuple[TauRange, RangeFit]] = {}
    for segment, fit in zip(gyro.segments, gyro.range_fits):
        span = math.log(segment.tau_max / segment.tau_min)
        old = best.get(segment.term)
        if old is None or span > math.log(old[0].tau_max / old[0].tau_min):
            best[segment.term] = (segment, fit)
    return best


def seeded_ranges(gyro) -> tuple[dict[str, TauRange], dict[str, RangeFit]]:
    """Each term's starting range for a ``GyroAnalysis``: its widest suggestion (enabled, with the
    analysis' own fit), else :data:`DEFAULT_SPAN` of the gyro's tau span (not enabled)."""
    best = best_suggestions(gyro)
    lo, hi = math.log10(gyro.allan.tau[0]), math.log10(gyro.allan.tau[-1])
    ranges = {}
    for t in TERMS:
        if t in best:
            ranges[t] = best[t][0]
        else:
            a, b = DEFAULT_SPAN[t]
            ranges[t] = TauRange(t, 10 ** (lo + a * (hi - lo)), 10 ** (lo + b * (hi - lo)), False)
    return ranges, {t: fit for t, (_, fit) in best.items()}
