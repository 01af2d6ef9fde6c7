"""How the Fusion tab writes a number it knows the uncertainty of, and a ratio in plain words.

:func:`with_uncertainty`: digits down to the second significant digit of the value's own standard
error (a 1-sigma estimated from ``n`` independent samples is uncertain by ``1/sqrt(2(n-1))`` of itself,
``core.fusion.metrics.std_rel_error``): 0.004567 ± 22 % is "0.0046", not "0.004567". A number whose
uncertainty is unknown gets :data:`UNKNOWN_DIGITS` significant digits.

:func:`ratio_words`: "1.43× lower", and within 10 % of 1 the difference in percent ("1 % lower"), so
a ratio is never written "1× lower".
"""

from __future__ import annotations

import math

#: significant digits of a number whose uncertainty is not known
UNKNOWN_DIGITS = 3
#: below this relative difference a ratio is said in percent
PERCENT_BELOW = 0.10


def with_uncertainty(value: float | None, rel_error: float) -> str:
    """``value`` to the decade of the second significant digit of ``|value| * rel_error`` (its
    standard error); :data:`UNKNOWN_DIGITS` significant digits when ``rel_error`` is not a finite
    positive number; "—" for None or NaN."""
    if value is None or not math.isfinite(value):
        return "—"
    sigma = abs(value) * rel_error
    if not (math.isfinite(sigma) and sigma > 0):
        return f"{value:.{UNKNOWN_DIGITS}g}"
    decimals = 1 - math.floor(math.log10(sigma))
    rounded = round(value, decimals)
    return f"{rounded:.{max(decimals, 0)}f}"


def ratio_words(ratio: float, lower: str = "lower", higher: str = "higher") -> str:
    """A ratio a/b >= 0 of two 1-sigmas in plain words, said of b: "1.43× lower" (a > b), "2.1× higher"
    (a < b), "4 % lower" or "0.3 % higher" within :data:`PERCENT_BELOW` of 1, "the same" at 1."""
    if not math.isfinite(ratio) or ratio <= 0:
        return "—"
    word = lower if ratio >= 1 else higher
    factor = ratio if ratio >= 1 else 1.0 / ratio
    if factor == 1.0:
        return "the same"
    if factor - 1.0 < PERCENT_BELOW:
        percent = 100.0 * (factor - 1.0)
        return f"{percent:.{0 if percent >= 1 else 1}f} % {word}"
    return f"{factor:.3g}× {word}"
