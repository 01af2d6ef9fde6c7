"""What each IEEE Std 952 term of the Allan tab means, as its check box, table header and fit tooltips say
it, and the warning on a slope fit over too few points to test its slope.

The readings follow IEEE Std 952-1997 Annex C: a line of the term's slope through sigma(tau) gives the
coefficient where it crosses a given tau (Q at sqrt(3) s, N at 1 s, K at 3 s, R at sqrt(2) s); bias
instability B has no crossing: the flat floor of sigma(tau) is sqrt(2 ln 2 / pi) B = 0.664 B, so the line
drawn (on the curve) sits at 0.664 B and the table's B is the line's level / 0.664.
"""

from __future__ import annotations

from vgyro_gui.core.channel_kinds import ACCELEROMETER, GYRO, ChannelKind
from vgyro_gui.core.noise.terms import FLICKER_FACTOR, TERM_INFO, TERMS

#: a slope fit over fewer points than this cannot show that the curve follows the slope
MIN_CHECKED_POINTS = 3

_MEANING = {
    "quantization": "white noise of the angle (the rate's resolution)",
    "angle_random_walk": "white noise of the rate",
    "bias_instability": "the bias' slow flicker (the floor of the curve)",
    "rate_random_walk": "a random walk of the bias",
    "rate_ramp": "a steady drift of the bias",
}
#: an accelerometer's readings of the terms that differ (IEEE Std 1293)
_ACCELEROMETER_MEANING = {
    "quantization": "white noise of the velocity (the acceleration's resolution)",
    "angle_random_walk": "white noise of the acceleration",
}


def reading_text(term: str) -> str:
    """How the coefficient is read off its line (IEEE Std 952), one sentence."""
    info = TERM_INFO[term]
    if term == "bias_instability":
        return (
            f"B = the flat line's level / {FLICKER_FACTOR:.3f} (IEEE Std 952: the floor of σ(τ) is "
            f"√(2 ln2/π) B = {FLICKER_FACTOR:.3f} B, so the line drawn on the curve sits at "
            f"{FLICKER_FACTOR:.3f} B)"
        )
    return f"{info.symbol} = the line's σ at τ = {info.read_tau_s:.3g} s (IEEE Std 952)"


def term_tooltip(term: str, kind: ChannelKind = GYRO) -> str:
    """Tooltip of a term's check box and table column: what it is (in ``kind``'s name of it), its
    slope, its reading and unit."""
    info = TERM_INFO[term]
    meaning = (_ACCELEROMETER_MEANING if kind is ACCELEROMETER else {}).get(term, _MEANING[term])
    standard = "IEEE Std 1293" if kind is ACCELEROMETER else "IEEE Std 952"
    return (
        f"{info.symbol}, {kind.term_name(term).replace('_', ' ')}: {meaning}; slope {info.slope:+g} on "
        f"the log-log plot.\n{reading_text(term).replace('IEEE Std 952', standard)}; in "
        f"{kind.units[TERMS.index(term)]}.\n"
        "Tick to fit a line of this slope over the range you drag on the plot."
    )


def few_points_warning(fit) -> str | None:
    """A warning when a slope fit (a ``RangeFit``) used fewer than :data:`MIN_CHECKED_POINTS` points:
    a line through one or two points fits any slope, so nothing says this term dominates there."""
    if fit.n_points >= MIN_CHECKED_POINTS:
        return None
    return (
        f"only {fit.n_points} point{'s' if fit.n_points != 1 else ''} in this range: it cannot show that "
        f"the curve follows slope {TERM_INFO[fit.term].slope:+g}; widen the range to "
        f"{MIN_CHECKED_POINTS} points or more"
    )
