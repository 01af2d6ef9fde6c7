"""Display units: how rates and IEEE Std 952 coefficients are shown (plots, tables, the CLI's text).

Everything inside vgyro stays in deg/s, s and the customary coefficient units (Q deg, N deg/h^0.5,
B deg/h, K deg/h^1.5, R deg/h^2); JSON files keep those too. Only what is shown changes:

=========== ============ ==========================================================
display     rate factor  coefficients shown in
=========== ============ ==========================================================
``deg/h``   3600         the customary units (unchanged)
``deg/s``   1            the customary units (unchanged)
``rad/s``   pi/180       SI: Q rad, N rad/s^0.5, B rad/s, K rad/s^1.5, R rad/s^2
=========== ============ ==========================================================

The SI factors follow from 1 deg = pi/180 rad and 1 h = 3600 s, per term:

- Q [deg] -> [rad]: x pi/180
- N [deg/h^0.5] -> [rad/s^0.5]: x (pi/180) / sqrt(3600) = (pi/180) / 60
- B [deg/h] -> [rad/s]: x (pi/180) / 3600
- K [deg/h^1.5] -> [rad/s^1.5]: x (pi/180) / 3600^1.5
- R [deg/h^2] -> [rad/s^2]: x (pi/180) / 3600^2

so that, e.g., N = 0.15 deg/h^0.5 shows as 4.363e-5 rad/s^0.5 (Kalibr's gyroscope_noise_density
in rad/s/sqrt(Hz) is the same number).
"""

from __future__ import annotations

import math
from dataclasses import replace

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient

_DEG = math.pi / 180.0
_HOUR = 3600.0
#: the display units and their factor from deg/s
RATE_SCALE = {"deg/h": _HOUR, "deg/s": 1.0, "rad/s": _DEG}
DISPLAY_UNITS = tuple(RATE_SCALE)
#: the coefficients' units shown with the rad/s display, and their factor from the customary units
#: (the customary unit's hours turned into seconds by the term's own factor, :data:`TERM_INFO`)
SI_COEFFICIENTS = {
    t: (TERM_INFO[t].unit.replace("deg", "rad").replace("/h", "/s"), _DEG / TERM_INFO[t].to_customary)
    for t in TERMS
}


def check_display_unit(units: str) -> str:
    """``units`` if it is one of :data:`DISPLAY_UNITS`, else ``ValueError`` naming the choices."""
    if units not in RATE_SCALE:
        raise ValueError(f"unknown display unit {units!r}: use one of {', '.join(DISPLAY_UNITS)}")
    return units


def rate_scale(units: str) -> float:
    """Factor from deg/s to the display unit ``units``."""
    return RATE_SCALE[check_display_unit(units)]


def coefficient_unit(term: str, units: str, customary: str) -> tuple[str, float]:
    """``(unit, factor)`` that the coefficient ``term`` (in its ``customary`` unit) shows in under the
    display unit ``units``: the customary unit (factor 1) for deg/s and deg/h, SI for rad/s."""
    check_display_unit(units)
    return SI_COEFFICIENTS[term] if units == "rad/s" else (customary, 1.0)


def display_coefficient(term: str, c: Coefficient, units: str) -> Coefficient:
    """``c`` (customary unit) converted to what the display unit ``units`` shows (value, 1-sigma and
    upper bound scaled; ``unit`` renamed)."""
    unit, factor = coefficient_unit(term, units, c.unit)
    if factor == 1.0:
        return c

    def scaled(v: float | None) -> float | None:
        return None if v is None else v * factor

    return replace(
        c, value=scaled(c.value), sigma=scaled(c.sigma), upper_bound=scaled(c.upper_bound), unit=unit
    )
