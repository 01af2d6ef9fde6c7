"""Numbers written as sure as they are: the text of a value with its 1-sigma, of a bound, of a ratio.

- :func:`with_sigma` / :func:`rounded`: the value rounded where its 1-sigma has two significant
  digits (``0.3546 ± 0.0093``; a value ±22 % uncertain gets two or three digits, never five),
  written as a plain decimal number; only past :data:`MAX_DECIMALS` decimals, or at 10^7 and above,
  each number gets its own exponent (``3.00e-09 ± 1.0e-10``).
- :func:`bound_text`: a bound as a bound, ``≤ 691 (2σ bound)`` (three significant digits: a bound
  is itself uncertain to tens of percent), never as a value.
- :func:`ratio_text`: a ratio in plain words, ``1.2 % lower`` under :data:`PERCENT_BELOW` (10 %), else
  ``2.35× lower``; never ``1× lower``.

Text only: every JSON keeps full precision.
"""

from __future__ import annotations

import math

#: the most decimals written before the numbers turn to exponents
MAX_DECIMALS = 8
#: differences below this fraction are written in percent (1.2 % lower), larger ones as a factor
PERCENT_BELOW = 0.10


def _decimals(sigma: float) -> int:
    """Decimals that give ``sigma`` two significant digits (negative: tens, hundreds...)."""
    return 1 - math.floor(math.log10(sigma))


def _sure(sigma: float | None) -> bool:
    return sigma is not None and math.isfinite(sigma) and sigma > 0


def with_sigma(value: float, sigma: float | None) -> str:
    """``"0.3546 ± 0.0093"``; without a usable sigma the value to 4 significant digits."""
    if not _sure(sigma):
        return f"{value:.4g}"
    assert sigma is not None  # _sure
    decimals = max(0, _decimals(sigma))
    if decimals <= MAX_DECIMALS and abs(value) < 1e7:
        return f"{value:.{decimals}f} ± {sigma:.{decimals}f}"
    magnitude = math.floor(math.log10(abs(value))) if value != 0 else math.floor(math.log10(sigma))
    digits = max(0, magnitude - math.floor(math.log10(sigma)) + 1)
    return f"{value:.{digits}e} ± {sigma:.1e}"


def rounded(value: float, sigma: float | None) -> str:
    """``value`` alone, rounded where ``sigma`` has two significant digits (``"0.3546"``; a sigma
    above the value's own digits rounds to tens: ``"690"``); without a usable sigma 4 significant
    digits."""
    if not _sure(sigma):
        return f"{value:.4g}"
    assert sigma is not None  # _sure
    decimals = _decimals(sigma)
    if decimals > MAX_DECIMALS or abs(value) >= 1e7:
        return with_sigma(value, sigma).split(" ± ")[0]
    if decimals >= 0:
        return f"{value:.{decimals}f}"
    return f"{round(value, decimals):.0f}"


def sigma_text(sigma: float) -> str:
    """A 1-sigma alone to two significant digits, as :func:`with_sigma` writes it (``"0.0000060"``)."""
    return with_sigma(sigma, sigma).split(" ± ")[1] if _sure(sigma) else f"{sigma:.2g}"


def scientific(value: float, sigma: float | None, digits: int = 4) -> str:
    """``value`` in exponent form with the decimals two significant digits of ``sigma`` give, at most
    ``digits`` (``"4.01e-04"`` for 4.0138e-4 ± 8e-5; without a usable sigma ``digits`` decimals): a
    column of numbers of different sizes, each as sure as it is."""
    if not _sure(sigma) or value == 0 or not math.isfinite(value):
        return f"{value:.{digits}e}"
    assert sigma is not None  # _sure
    decimals = math.floor(math.log10(abs(value))) - math.floor(math.log10(sigma)) + 1
    return f"{value:.{min(digits, max(0, decimals))}e}"


def bound_text(bound: float, level: int = 2) -> str:
    """``"≤ 691 (2σ bound)"``: an upper bound at ``level`` sigma, three significant digits."""
    return f"≤ {_plain(bound)} ({level}σ bound)"


def _plain(x: float) -> str:
    """Three significant digits without an exponent between 1e-4 and 1e7."""
    if x == 0 or not math.isfinite(x) or not 1e-4 <= abs(x) < 1e7:
        return f"{x:.3g}"
    decimals = max(0, 2 - math.floor(math.log10(abs(x))))
    return f"{x:.{decimals}f}"


def ratio_text(ratio: float, sigma: float | None = None, lower: str = "lower", higher: str = "higher") -> str:
    """How much smaller (``ratio`` > 1, e.g. VG1/VG2: VG2 is lower) or larger (< 1) the second of two
    numbers is: ``"1.2 % lower"``, ``"2.35× lower"``, ``"30 % higher"``; ``"equal"`` to 0.05 %. With
    the ratio's 1-sigma ``sigma``, a difference under 2 sigma says so: ``"1.2 % lower, within its
    ±29 % uncertainty"``."""
    if not math.isfinite(ratio) or ratio <= 0:
        return "not comparable"
    text = _ratio_words(ratio, lower, higher)
    if sigma is not None and _sure(sigma) and abs(ratio - 1.0) < 2.0 * sigma:
        text += f", within its ±{sigma / ratio * 100:.2g} % uncertainty"
    return text


def _ratio_words(ratio: float, lower: str, higher: str) -> str:
    word = lower if ratio >= 1 else higher
    factor = ratio if ratio >= 1 else 1.0 / ratio
    change = 1.0 - 1.0 / ratio if ratio >= 1 else 1.0 / ratio - 1.0  # of the first number
    if abs(change) < 5e-4:
        return "equal"
    if abs(change) < PERCENT_BELOW:
        return f"{change * 100:.2g} % {word}" if abs(change) < 0.01 else f"{change * 100:.1f} % {word}"
    return f"{factor:.3g}× {word}"
