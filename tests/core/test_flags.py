"""core.flags: one definition of the flags every export carries."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vgyro_gui.core.flags import (
    BOUND,
    CLIPPED,
    DOUBTFUL,
    FIT_REJECTED,
    FLAGS,
    MEANING,
    MOTION,
    STUCK,
    coefficient_flags,
    flags_text,
    gyro_flags,
    ordered,
)
from vgyro_gui.core.gridded import DataQuality
from vgyro_gui.core.motion import Motion
from vgyro_gui.core.noise.terms import Coefficient
from vgyro_gui.core.stuck import Rail, StuckRun, StuckSamples


def test_a_coefficient_flags_its_bound_and_a_sigma_over_half_its_value():
    assert coefficient_flags(Coefficient(None, None, 691.0, "deg/h^1.5")) == (BOUND,)
    assert coefficient_flags(Coefficient(10.0, 6.0, None, "deg/h")) == (DOUBTFUL,)
    assert coefficient_flags(Coefficient(10.0, 4.0, None, "deg/h")) == ()
    assert coefficient_flags(Coefficient(None, None, None, "deg")) == ()
    both = coefficient_flags(Coefficient(None, None, 1.0, "deg"), [MOTION, FIT_REJECTED])
    assert both == (BOUND, FIT_REJECTED, MOTION) and flags_text(both) == "bound; fit rejected; motion"
    assert set(MEANING) == set(FLAGS)
    with pytest.raises(ValueError, match="unknown"):
        ordered(["spiky"])


def test_a_gyro_flags_its_stuck_and_clipped_samples_and_a_rejected_fit():
    stuck = StuckSamples(runs=(StuckRun(1, 100, 50, 0.5),), rails=(Rail(2, 250.0, 40),), constant=())
    quality = DataQuality("all", 1000, 1000, 0, 0, 0, 100.0, stuck=stuck)
    assert gyro_flags(quality, 0) == ()
    assert gyro_flags(quality, 1, fit_rejected=True) == (FIT_REJECTED, STUCK)
    assert gyro_flags(quality, 2) == (CLIPPED,)
    assert gyro_flags(None, 0, fit_rejected=True) == (FIT_REJECTED,)


def test_motion_in_the_samples_used_flags_every_gyro_and_the_static_segment_does_not():
    one = np.array([10])
    motion = Motion(one, one + 20, np.array([5.0]), np.array([0]), np.zeros(2), np.ones(2), 1000)
    moving = DataQuality("all", 1000, 1000, 0, 0, 0, 100.0, motion=motion)
    assert gyro_flags(moving, 1) == (MOTION,)
    assert gyro_flags(replace(moving, segment="static"), 1) == ()
