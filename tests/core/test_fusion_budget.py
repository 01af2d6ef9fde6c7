"""The fusion's time budget (issue 31): a fusion whose measured cost model says it would run far past
FUSION_BUDGET_S is refused before any work, in one line saying what to do; the model follows its
measurements; a fusion inside the budget is not touched."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest

from vgyro_gui.core.fusion.checks import FUSION_BUDGET_S, check_budget, fusion_seconds, samples_needed
from vgyro_gui.core.fusion.options import FusionOptions
from vgyro_gui.core.fusion.pipeline import fuse
from vgyro_gui.errors import DataError


@pytest.mark.parametrize(
    "gyros, samples, measured_s",
    [(2, 3_000, 5.6), (2, 100_000, 11.5), (16, 3_000, 9.8), (16, 30_000, 33.9), (32, 30_000, 213.0)],
)
def test_the_model_follows_its_measurements(gyros, samples, measured_s):
    # the runs the constants were fitted to (2 shared cores, loaded): within a factor 1.5
    assert measured_s / 1.5 < fusion_seconds(samples, gyros) < measured_s * 1.5


@pytest.mark.parametrize("samples, measured_s", [(1_000_000, 11.3), (43_200_000, 240.0)])
def test_long_records_of_three_gyros_are_not_overestimated_into_a_refusal(samples, measured_s):
    # 3 gyros, load 8-9 (issue 32): 10^6 samples at 100 Hz, and the overnight 12 h at 1 kHz (3-5 min);
    # the model may err on the long side, at most 3x, never refuse what runs in minutes
    assert measured_s / 1.5 < fusion_seconds(samples, 3) < 3 * measured_s
    check_budget(samples, 3, FusionOptions())


def test_the_model_grows_with_the_samples_the_gyros_and_the_sweep():
    assert fusion_seconds(10**6, 32) > 3 * FUSION_BUDGET_S  # 32 gyros of 1e6 samples: hours
    assert fusion_seconds(10**6, 3) < FUSION_BUDGET_S / 10  # 3 gyros of 1e6 samples: about a minute
    assert fusion_seconds(10**5, 8, FusionOptions(tradeoff=True)) > fusion_seconds(10**5, 8)


def test_a_fusion_far_past_the_budget_is_refused_before_any_work():
    data = np.broadcast_to(np.float64(0.1), (2_000_000, 32))  # 512 MB if it were real: a view
    tracemalloc.start()
    started = time.perf_counter()
    with pytest.raises(DataError) as error:
        fuse(data, 100.0)
    took = time.perf_counter() - started
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    text = str(error.value)
    assert "\n" not in text and "32 gyros x 2,000,000 samples: estimated" in text, text
    assert "--samples" in text and "fewer gyros" in text and "decimated" in text, text
    assert took < 1.0 and peak < 10 * 1024**2, (took, peak)
    fit = int(text.split("--samples ")[1].split(",")[0])
    assert fusion_seconds(fit, 32) <= FUSION_BUDGET_S < fusion_seconds(2 * fit, 32)


def test_the_samples_are_not_offered_when_too_few_would_fit(monkeypatch):
    from vgyro_gui.core.fusion import checks

    monkeypatch.setattr(checks, "FUSION_BUDGET_S", checks._FIXED_S + 1.0)  # a budget nothing fits
    with pytest.raises(DataError) as error:
        check_budget(samples_needed(FusionOptions()) * 4, 32, FusionOptions())
    assert "--samples" not in str(error.value) and "fewer gyros" in str(error.value)
