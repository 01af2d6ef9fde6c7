"""How the Fusion tab writes a number it knows the uncertainty of, and a ratio in plain words: the
Fusion tab's use of :mod:`vgyro_gui.core.number_text` (the CLI's), with its "—" for a number it has not.

:func:`with_uncertainty`: digits down to the second significant digit of the value's own standard
error (a 1-sigma estimated from ``n`` independent samples is uncertain by ``1/sqrt(2(n-1))`` of itself,
``core.fusion.metrics.std_rel_error``): 0.004567 ± 22 % is "0.0046", not "0.004567". A number whose
uncertainty is unknown gets :data:`UNKNOWN_DIGITS` significant digits.

:func:`ratio_words`: "1.43× lower", and within 10 % the difference in percent ("1.2 % lower"), so a
ratio is never written "1× lower".
"""

from __future__ import annotations

import math

from vgyro_gui.core.number_text import ratio_text, rounded

#: significant digits of a number whose uncertainty is not known
UNKNOWN_DIGITS = 3


def with_uncertainty(value: float | None, rel_error: float) -> str:
    """``value`` to the decade of the second significant digit of ``|value| * rel_error`` (its
    standard error); :data:`UNKNOWN_DIGITS` significant digits when ``rel_error`` is not a finite
    positive number; "—" for None or NaN."""
    if value is None or not math.isfinite(value):
        return "—"
    sigma = abs(value) * rel_error
    if not (math.isfinite(sigma) and sigma > 0):
        return f"{value:.{UNKNOWN_DIGITS}g}"
    return rounded(value, sigma)


def ratio_words(ratio: float, lower: str = "lower", higher: str = "higher") -> str:
    """A ratio a/b > 0 of two 1-sigmas in plain words, said of b (:func:`~vgyro_gui.core.number_text.
    ratio_text`): "1.43× lower" (a > b), "2× higher" (a < b), "1.2 % lower" within 10 %, "equal"; "—"
    for a ratio that is not a positive number."""
    if not math.isfinite(ratio) or ratio <= 0:
        return "—"
    return ratio_text(ratio, None, lower, higher)
