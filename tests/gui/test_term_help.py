"""A slope fit over too few points to test its slope is flagged (the Allan tab's table shows it)."""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.noise.range_fit import fit_range
from vgyro_gui.gui.allan.term_help import MIN_CHECKED_POINTS, few_points_warning, reading_text


def _octave_curve():
    rng = np.random.default_rng(5)
    return allan_deviation(np.cumsum(rng.normal(0.0, 1e-3, 200_000)), 100.0, taus="octave")


def test_a_two_point_k_fit_is_warned_about_and_a_wider_one_is_not():
    allan = _octave_curve()
    tau = allan.tau
    two = fit_range(allan, "rate_random_walk", tau[-4], tau[-3])
    assert two.n_points == 2
    warning = few_points_warning(two)
    assert warning is not None and "only 2 points" in warning and "+0.5" in warning
    wide = fit_range(allan, "rate_random_walk", tau[-8], tau[-3])
    assert wide.n_points >= MIN_CHECKED_POINTS
    assert few_points_warning(wide) is None


def test_the_readings_follow_ieee_952():
    assert "0.664" in reading_text("bias_instability")
    assert "τ = 1 s" in reading_text("angle_random_walk")
    assert "τ = 3 s" in reading_text("rate_random_walk")
