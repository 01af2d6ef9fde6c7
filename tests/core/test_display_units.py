"""Display units: rad/s beside deg/s and deg/h, and the IEEE coefficients' SI equivalents."""

from __future__ import annotations

import math

import pytest

from vgyro_gui.core.display_units import (
    DISPLAY_UNITS,
    coefficient_unit,
    display_coefficient,
    rate_scale,
)
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient

DEG = math.pi / 180


def test_rate_factors():
    assert DISPLAY_UNITS == ("deg/h", "deg/s", "rad/s")
    assert rate_scale("deg/s") == 1.0
    assert rate_scale("deg/h") == 3600.0
    assert rate_scale("rad/s") == pytest.approx(DEG)
    with pytest.raises(ValueError, match="rad/s"):
        rate_scale("mrad/s")


@pytest.mark.parametrize("term", TERMS)
def test_si_coefficient_reads_the_si_allan_line_as_the_customary_one_reads_the_deg_line(term):
    """Each coefficient is read off its Allan line at a fixed tau (IEEE Std 952); the same line in rad/s
    must give the SI coefficient: K reads sigma(3 s), N sigma(1 s), ... in any consistent unit system.
    This checks the factors from the physics, not from the table that defines them."""
    info = TERM_INFO[term]
    level_deg_s = 0.0123  # the line adev = level * tau^slope, adev in deg/s
    customary = info.coefficient_from_line(level_deg_s)
    unit, factor = coefficient_unit(term, "rad/s", info.unit)
    assert unit.startswith("rad")
    # in SI the reading is adev(read_tau) [rad/s] * read_factor, with tau in s
    si_reading = level_deg_s * DEG * info.read_tau_s**info.slope * info.read_factor
    assert customary * factor == pytest.approx(si_reading, rel=1e-12)


def test_arw_example_and_the_customary_units_stay_for_degrees():
    n = Coefficient(0.15, 0.01, None, "deg/h^0.5")
    shown = display_coefficient("angle_random_walk", n, "rad/s")
    assert shown.unit == "rad/s^0.5"
    assert shown.value == pytest.approx(0.15 * DEG / 60)  # 4.363e-5
    assert shown.sigma == pytest.approx(0.01 * DEG / 60)
    bound = display_coefficient("rate_ramp", Coefficient(None, None, 2.0, "deg/h^2"), "rad/s")
    assert (bound.value, bound.unit) == (None, "rad/s^2")
    assert bound.upper_bound == pytest.approx(2.0 * DEG / 3600**2)
    for units in ("deg/s", "deg/h"):
        assert display_coefficient("angle_random_walk", n, units) is n
