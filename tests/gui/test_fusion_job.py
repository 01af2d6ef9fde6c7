"""fuse_streamed (no Qt): the core's numbers, partial outputs as the filters go, checked edits."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.fusion_pipeline import FusionOptions, estimate_terms, fuse, resolve_terms
from vgyro_gui.core.fusion_sim import simulate_paper_array
from vgyro_gui.errors import DataError
from vgyro_gui.gui.fusion_job import FusionInputs, fuse_streamed

NAMES = ("gyro1", "gyro2", "gyro3")


@pytest.fixture(scope="module")
def data():
    return simulate_paper_array(6000, seed=5)


def inputs(data, correlation=None, **options):
    terms = resolve_terms(NAMES, estimate_terms(data, 100.0))
    opts = FusionOptions(dynamic=False, **options)
    return FusionInputs(data, 100.0, NAMES, terms, correlation, opts)


def test_equals_fuse_and_streams_growing_outputs(data):
    partials = []
    run = fuse_streamed(inputs(data), on_partial=lambda p: partials.append((p.stage, p.vg1.size, p.vg2)))
    expected = fuse(data, 100.0, NAMES, FusionOptions(dynamic=False), terms=estimate_terms(data, 100.0))
    np.testing.assert_allclose(run.result.vg1, expected.vg1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.result.vg2, expected.vg2, rtol=0, atol=1e-12)
    assert run.result.ratio == pytest.approx(expected.ratio, rel=1e-9)
    assert [n for stage, n, _ in partials if stage == "vg1"] == [2000, 4000, 6000]
    assert [v.size for stage, _, v in partials if stage == "vg2"] == [2000, 4000, 6000]


def test_an_edited_correlation_is_used_and_checked(data):
    rho = np.eye(3)
    run = fuse_streamed(inputs(data, correlation=rho))
    assert run.correlation_edited and np.array_equal(run.result.correlation, rho)
    bad = np.array([[1.0, 0.9, -0.9], [0.9, 1.0, 0.9], [-0.9, 0.9, 1.0]])  # not positive semi-definite
    with pytest.raises(DataError, match="positive semi-definite"):
        fuse_streamed(inputs(data, correlation=bad))
