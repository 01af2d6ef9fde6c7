"""A slope the points reject is marked ⚠ unless the joint model explains the departure (the term
carries over half the variance there and the line reads it as high as that share says): the demo's
Q over 0.01 to 0.04 s, where N carries 10 to 32 % of the variance, is no longer a ⚠ in every cell."""

from __future__ import annotations

from dataclasses import replace

import pytest

from vgyro_gui import assets
from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.gui.allan.fit_overlays import explained, range_note, slope_warning
from vgyro_gui.io.loader import load_recording


@pytest.fixture(scope="module")
def sample():
    recording = load_recording(assets.resource_path(assets.SAMPLE_RECORDING))
    return analyze_recording(recording, AnalysisSettings())


def _q(gyro):
    return next(f for f in gyro.range_fits if f.term == "quantization")


def test_the_demos_q_departs_from_its_slope_as_the_joint_model_says(sample):
    for gyro in sample.gyros:
        fit = _q(gyro)
        assert fit.rejected and fit.n_points == 3  # the points do reject slope -1
        share = explained(fit, gyro.joint)
        assert share is not None and 0.5 <= share < 0.8
        assert slope_warning(fit, gyro.joint) is None
        note = range_note(fit, gyro.joint)
        assert "as the joint model says" in note and "high" in note and "the joint fit says" in note
        assert slope_warning(fit) is not None  # without the joint fit nothing explains it


def test_a_rejected_line_far_from_the_joint_value_or_a_rejected_joint_fit_keeps_its_mark(sample):
    gyro = sample.gyros[0]
    fit = _q(gyro)
    doubled = replace(fit, coefficient=replace(fit.coefficient, value=2 * fit.coefficient.value))
    warning = slope_warning(doubled, gyro.joint)
    assert warning is not None and "misreads Q" in warning and "move the range" in warning
    half = 0.5 * gyro.joint.terms["quantization"].value
    low = replace(fit, coefficient=replace(fit.coefficient, value=half))
    assert slope_warning(low, gyro.joint) is not None  # below the joint value: no share explains it
    rejected_joint = replace(gyro.joint, p_value=1e-9)
    assert rejected_joint.rejected and slope_warning(fit, rejected_joint) is not None
    n = next(f for f in gyro.range_fits if f.term == "angle_random_walk")
    assert not n.rejected and explained(n, gyro.joint) is None and slope_warning(n, gyro.joint) is None
