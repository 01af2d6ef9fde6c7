"""The trade-off sweep: a bandwidth the gyros cannot reach is left out and listed, not the whole sweep."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse, tradeoff_sweep
from vgyro_gui.core.fusion.tradeoff import sweep_bandwidths
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.errors import DataError


@pytest.fixture(scope="module")
def run():
    data = simulate_paper_array(6000, seed=3)
    return fuse(data, 100.0, options=FusionOptions(dynamic=False)), data


def test_a_bandwidth_out_of_reach_is_left_out_and_listed(run):
    result, data = run
    # 60 s of the paper's array give K of 430-770 deg/h^1.5 (the slope fit of so short a record): even
    # the smallest omega step is faster than 0.01 Hz, and the sweep used to fail as a whole for it
    sweep = tradeoff_sweep(result, data)
    assert sweep.unreachable_hz == (0.01,)
    np.testing.assert_array_equal(sweep.bandwidths_hz, sweep_bandwidths(100.0)[1:])
    assert all(v.shape == sweep.bandwidths_hz.shape and np.isfinite(v).all() for v in sweep.std.values())
    assert sweep.to_dict()["unreachable_hz"] == [0.01]
    # a rate random walk 100 x larger: only the fast end of the sweep is in reach
    fast = replace(result, terms=tuple(replace(t, K_deg_h15=t.K_deg_h15 * 100) for t in result.terms))
    faster = tradeoff_sweep(fast, data)
    assert faster.bandwidths_hz.min() > 1.0 and len(faster.unreachable_hz) == 5
    assert sorted([*faster.unreachable_hz, *faster.bandwidths_hz]) == sorted(sweep_bandwidths(100.0))


def test_no_bandwidth_in_reach_is_an_error_saying_so(run):
    result, data = run
    hopeless = replace(result, terms=tuple(replace(t, K_deg_h15=t.K_deg_h15 * 1e12) for t in result.terms))
    with pytest.raises(DataError, match="no bandwidth of the sweep is reachable"):
        tradeoff_sweep(hopeless, data)


def test_the_bandwidths_a_60_s_record_is_short_for_are_listed_as_doubtful(run):
    result, data = run
    sweep = tradeoff_sweep(result, data)
    # 54 s after the warm-up hold 2 pi f T independent samples: fewer than 51 (±10 %) below 0.15 Hz
    assert sweep.doubtful_hz == (0.03, 0.1)
    assert sweep.to_dict()["doubtful_hz"] == [0.03, 0.1]


def test_a_bandwidth_whose_filters_do_not_settle_is_left_out_not_an_error(run):
    """K left out (0) for two gyros: their biases have no random walk, and at the slow bandwidths no
    omega step gives the filters a steady gain. Those bandwidths are listed; the rest are swept."""
    result, data = run
    without_k = tuple(replace(t, K_deg_h15=0.0) if i < 2 else t for i, t in enumerate(result.terms))
    sweep = tradeoff_sweep(replace(result, terms=without_k), data)
    assert sweep.unreachable_hz and sweep.bandwidths_hz.size
    assert sorted([*sweep.unreachable_hz, *sweep.bandwidths_hz]) == sorted(sweep_bandwidths(100.0))
    assert all(np.isfinite(v).all() for v in sweep.std.values())
