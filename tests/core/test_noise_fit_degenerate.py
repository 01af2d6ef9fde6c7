"""The joint fit's choice of terms never picks a subset whose every term came out at zero (a garbled
gappy record from ``serve-sim --garbage 0.5 --corrupt 0.2 --drop 0.1`` ended in ``KeyError: ()``)."""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.noise.fit import _choose
from vgyro_gui.core.noise.joint_model import N_COLUMNS


def _coef(**values: float) -> np.ndarray:
    coef = np.zeros(N_COLUMNS)
    for k, v in values.items():
        coef[int(k[1:])] = v
    return coef


def test_a_subset_fitted_all_at_zero_is_no_model():
    fits = {
        (1,): (_coef(), 1.0),  # the lowest chi2, but every term at zero: what the KeyError came from
        (1, 2): (_coef(k1=1e-6, k2=1e-8), 5.0),
        (2,): (_coef(k2=1e-8), 9.0),
    }
    assert _choose(fits, detection_chi2=1.0) == [1, 2]


def test_no_model_at_all_is_an_empty_choice():
    assert _choose({(1,): (_coef(), 1.0)}, detection_chi2=1.0) == []
