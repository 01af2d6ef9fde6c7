"""How far a fusion's 1-sigma can be trusted: the independent samples behind it, and the notes that
say when the record is short for the bandwidth or the noise model the filters rest on was rejected."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from vgyro_gui.core.fusion.bandwidth import lowpass_alpha
from vgyro_gui.core.fusion.diagnosis import diagnosis
from vgyro_gui.core.fusion.metrics import DOUBTFUL_STD_ERROR, independent_samples, std_rel_error
from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.io.results import fusion_to_json


@pytest.mark.parametrize(("hz", "seconds"), [(0.05, 60.0), (0.5, 20.0)])
def test_the_spread_of_a_low_passed_1_sigma_is_that_of_2_pi_f_t_independent_samples(hz, seconds):
    rate, rng = 100.0, np.random.default_rng(7)
    a, n = lowpass_alpha(hz, rate), int(seconds * rate)
    settled = lfilter([a], [1.0, a - 1.0], rng.normal(size=(400, n + 2000)), axis=1)[:, 2000:]
    spread = settled.std(axis=1)
    predicted = std_rel_error(independent_samples(n, rate, hz))
    # 400 records: the spread itself is known to 1 / sqrt(2 x 400) = 3.5 %
    assert spread.std() / spread.mean() == pytest.approx(predicted, rel=0.15)
    assert independent_samples(n, rate, None) == n  # unfiltered: every sample


@pytest.fixture(scope="module")
def short_run():
    return fuse(simulate_paper_array(6000, seed=5), 100.0, options=FusionOptions(dynamic=False))


def test_a_60_s_record_says_its_vg_1_sigma_rest_on_few_samples(short_run):
    vg1 = short_run.metrics["vg1"]
    assert vg1.independent_samples == pytest.approx(2 * np.pi * short_run.vg1_bandwidth_hz * 54.0, rel=1e-9)
    assert vg1.doubtful and vg1.std_rel_error > DOUBTFUL_STD_ERROR
    [note] = [n for n in diagnosis(short_run) if n.startswith("the record is short")]
    assert f"VG1's on {vg1.independent_samples:.0f} (±{vg1.std_rel_error:.0%})" in note
    assert "after the warm-up, or a wider bandwidth" in note
    document = fusion_to_json(short_run)
    assert document["outputs"]["vg1"]["std_rel_error"] == pytest.approx(vg1.std_rel_error)
    assert note in document["notes"]


def test_a_wide_bandwidth_on_the_same_record_is_sure_enough(short_run):
    wide = fuse(
        simulate_paper_array(6000, seed=5), 100.0, options=FusionOptions(dynamic=False, bandwidth_hz=1.0)
    )
    assert not wide.metrics["vg1"].doubtful and not wide.metrics["vg2"].doubtful
    assert not any(n.startswith("the record is short") for n in diagnosis(wide))


def test_a_gyro_whose_noise_model_is_rejected_is_named_and_flagged_in_the_json():
    rng = np.random.default_rng(0)
    x = rng.normal(0.0, 0.1, (60_000, 3))
    x[:, 2] += 0.3 * np.sin(2 * np.pi * 0.7 * np.arange(60_000) / 100.0)  # a tone: a bump no term makes
    result = fuse(x, 100.0, options=FusionOptions(dynamic=False))
    assert [t.fit_rejected for t in result.terms] == [False, False, True]
    assert any(n.startswith("the noise model of gyro3 was rejected") for n in diagnosis(result))
    assert [t["fit_rejected"] for t in fusion_to_json(result)["parameters"]["terms"]] == [False, False, True]
