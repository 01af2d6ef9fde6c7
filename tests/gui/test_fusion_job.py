"""TabFusion (no Qt): the Fusion tab's widgets read the core's FusionResult, nothing computed twice."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.fusion_pipeline import FusionOptions, PartialFusion, estimate_terms, fuse, resolve_terms
from vgyro_gui.core.fusion_sim import simulate_paper_array
from vgyro_gui.gui import fusion_job
from vgyro_gui.gui.fusion_job import TabFusion

NAMES = ("gyro1", "gyro2", "gyro3")


@pytest.fixture(scope="module")
def data():
    return simulate_paper_array(6000, seed=5)


@pytest.fixture(scope="module")
def terms(data):
    return resolve_terms(NAMES, estimate_terms(data, 100.0))


def test_an_edited_run_reads_as_the_tab_shows_it(data, terms):
    # what the tab's run() does: the panel's terms and edited rho, BIC order, partial outputs
    partials = []
    options = FusionOptions(arma_selection="bic")
    result = fuse(data, 100.0, NAMES, options, terms, correlation=np.eye(3), on_partial=partials.append)
    run = TabFusion(result)
    assert run.correlation_edited and np.array_equal(run.result.correlation, np.eye(3))
    assert (
        run.arma_selection == "bic" and run.arma_scores is result.arma_scores and len(run.arma_scores) == 11
    )
    assert run.trace is result.dynamic.trace and run.trace.vg1.size == 4800
    assert [p.vg1.size for p in partials if p.stage == "vg1"] == [2000, 4000, 6000]
    assert fusion_job.PartialFusion is PartialFusion  # what the plots import is the core's


def test_a_plain_run_has_no_scores_no_trace_and_a_computed_rho(data, terms):
    run = TabFusion(fuse(data, 100.0, NAMES, FusionOptions(dynamic=False), terms))
    assert not run.correlation_edited and run.arma_selection == "fixed" and run.arma_scores == {}
    assert run.trace is None
