"""What of the record's length a fusion holds at once (issue 32: ``vgyro fuse`` of 12 h x 3 at 1 kHz
within 2.5 GB): each output's metrics are taken with no other output alive (``keep_outputs=False``),
and ``fuse_input(..., overwrite_data=True)`` detrends a recording's own samples in place."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from vgyro_gui.core.fusion import beside, comparison_job, pipeline
from vgyro_gui.core.fusion.options import FusionOptions
from vgyro_gui.core.fusion.recording_input import fuse_input, fusion_input, writeable_samples
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

SAMPLES = 12_000


def _columns_alive(samples: int) -> float:
    """The memory traced now in blocks of at least one record-length float64 column, in such columns."""
    column = samples * 8
    traces = tracemalloc.take_snapshot().traces
    return sum(t.size for t in traces if t.size >= column) / column


def test_each_output_s_metrics_are_taken_with_no_other_output_alive(monkeypatch):
    """At every output's metrics (the mean, VG1, VG2, the comparison's three, the gyros' own Allan
    deviations) the run holds, beside the data (made before the tracing, detrended in place), at most
    the output measured. Before, the mean and VG1 were measured together, and the comparison ran while
    VG2 was still held: 2 columns (tracemalloc, which sees numpy's arrays)."""
    monkeypatch.setattr(beside, "runs_beside", lambda gyros, samples: False)  # one stage at a time
    alive: list[float] = []

    def watched(measure):
        def metrics(x, *args, **kwargs):
            if tracemalloc.is_tracing():
                alive.append(_columns_alive(SAMPLES))
            return measure(x, *args, **kwargs)

        return metrics

    monkeypatch.setattr(pipeline, "output_metrics", watched(pipeline.output_metrics))
    monkeypatch.setattr(comparison_job, "output_metrics", watched(comparison_job.output_metrics))
    data = simulate_array(PAPER_PRESET, SAMPLES, 100.0, seed=5)
    options = FusionOptions(compare=True, dynamic=False, keep_outputs=False)
    terms = [GyroTermsUsed(f"g{i}", g.N, g.K, g.Q, {}, g.B) for i, g in enumerate(PAPER_PRESET)]
    tracemalloc.start()
    try:  # the simulation's terms and correlation given: the run traced is the fusion proper
        pipeline.fuse(data, 100.0, options=options, terms=terms, correlation=np.eye(3), overwrite_data=True)
    finally:
        tracemalloc.stop()
    assert len(alive) == 9  # the mean, VG1, VG2, three gyros, the comparison's three
    assert max(alive) <= 1.01, alive


def test_a_recording_s_own_samples_are_detrended_in_place_with_the_same_numbers():
    data = simulate_array(PAPER_PRESET, SAMPLES, 100.0, seed=6)
    t = np.arange(SAMPLES) / 100.0

    def recording() -> Recording:
        return Recording(path=None, t=t, gyros=data.copy(), names=("g1", "g2", "g3"), rate_hz=100.0)

    options = FusionOptions(compare=False, dynamic=False, keep_outputs=False)
    copied = fuse_input(fusion_input(recording()), options)
    rec = recording()
    assert not rec.gyros.flags.writeable
    given = fusion_input(rec)
    in_place = fuse_input(given, options, overwrite_data=True)
    assert np.shares_memory(in_place.fused, rec.gyros)
    assert np.array_equal(in_place.fused, copied.fused)
    assert in_place.metrics == copied.metrics and in_place.arma == copied.arma


def test_samples_of_read_only_memory_are_not_made_writeable():
    frozen = np.zeros((10, 2))
    frozen.flags.writeable = False
    view = frozen.view()
    assert writeable_samples(view) is view and not view.flags.writeable
    assert writeable_samples(np.frombuffer(bytes(160)).reshape(10, 2)).flags.writeable is False


@pytest.mark.parametrize("samples", [3, 65_536 * 2 + 3])
def test_the_blocked_1_sigma_is_numpy_s_with_and_without_gaps(samples):
    x = np.random.default_rng(1).standard_normal(samples) * 0.01 + 5.0
    assert pipeline.present_std(x) == pytest.approx(np.std(x), rel=1e-13, abs=0)
    x[::7] = np.nan
    assert pipeline.present_std(x) == pytest.approx(np.nanstd(x), rel=1e-13, abs=1e-300)
    assert np.isnan(pipeline.present_std(np.full(5, np.nan)))
