"""Fusion across gaps (issue 13, item 2): NaN rows (no gyro) are predicted over and give NaN outputs;
NaN cells (one gyro) update with the others; metrics use the samples present; the ARMA fit takes the
gaps of its series. And the stream: fusion in blocks equals the batch computation."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy_reference import filterpy_with_gaps
from scipy.signal import lfilter

from vgyro_gui.core.fusion import arma as arma_module
from vgyro_gui.core.fusion import pipeline
from vgyro_gui.core.fusion.arma import fit_arma, fit_ls, fit_mle
from vgyro_gui.core.fusion.pipeline import FusionOptions, GyroTermsUsed, fuse
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.core.simulation.paper_array import PAPER_CORRELATION, simulate_paper_array

RATE = 100.0
TERMS = tuple(
    GyroTermsUsed(f"gyro{i + 1}", n, k, 0.001, {"N": "fit", "K": "fit", "Q": "fit"}, b)
    for i, (n, k, b) in enumerate(((0.355, 52.3, 11.2), (0.315, 120.3, 9.0), (0.314, 61.4, 10.1)))
)
OPTIONS = FusionOptions(bandwidth_hz=2.0, dynamic=False)


@pytest.fixture(scope="module")
def clean() -> np.ndarray:
    return simulate_paper_array(12_000, seed=8)


def _with_gaps(data: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """3 % of the rows removed (1 s bursts and single rows), and 0.5 % single cells."""
    rng = np.random.default_rng(3)
    gapped = data.copy()
    rows = np.zeros(len(data), bool)
    for start in (2_000, 5_500, 9_100):
        rows[start : start + 100] = True
    rows[rng.choice(len(data), 60, replace=False)] = True
    gapped[rows] = np.nan
    cells = np.zeros(data.shape, bool)
    candidates = np.flatnonzero(~rows)
    for i in rng.choice(candidates, 60, replace=False):
        cells[i, rng.integers(3)] = True
    gapped[cells] = np.nan
    return gapped, rows, cells


def _fuse(data, **kw):
    return fuse(data, RATE, options=OPTIONS, terms=TERMS, correlation=PAPER_CORRELATION, **kw)


def test_outputs_are_nan_exactly_in_the_gap_rows_and_metrics_use_the_rest(clean):
    gapped, rows, cells = _with_gaps(clean)
    r = _fuse(gapped)
    assert r.missing_rows == rows.sum() and r.missing_cells == cells.sum()
    for key, x in {"vg1": r.vg1, "vg2": r.vg2, **r.outputs}.items():
        assert np.all(np.isnan(x[rows])), key  # never invented
        if key in ("vg1", "vg2", "full_model"):
            assert np.all(np.isfinite(x[~rows])), key  # a single missing gyro: the others update
    assert np.all(np.isnan(r.mean[rows | cells.any(axis=1)]))  # the mean of all gyros does not exist
    whole = _fuse(clean)
    for key in ("vg1", "vg2", "mean", "mean_lowpass", "weighted_mean_lowpass", "full_model"):
        m = r.metrics[key]
        assert np.isfinite(m.std), key
        assert m.note.startswith("no ARW") if m.arw_deg_rh is None else np.isfinite(m.arw_deg_rh), key
        assert m.std == pytest.approx(whole.metrics[key].std, rel=0.1), key


def test_the_detrend_fits_each_gyro_on_its_samples_at_their_own_times(clean):
    """The data as fused: each gyro's cubic fitted over its samples present, at their own times (a
    gap shifts nothing), the Legendre least squares of numpy on those samples, to rounding."""
    gapped, rows, cells = _with_gaps(clean + 0.5 * np.linspace(-1, 1, len(clean))[:, None] ** 3)
    fused = _fuse(gapped).fused
    x = np.linspace(-1, 1, len(gapped))
    for j in range(gapped.shape[1]):
        present = np.isfinite(gapped[:, j])
        fit = np.polynomial.legendre.Legendre.fit(x[present], gapped[present, j], 3, domain=[-1, 1])
        expected = gapped[present, j] - fit(x[present])
        np.testing.assert_allclose(
            fused[present, j], expected, rtol=0, atol=1e-12 * np.ptp(gapped[present, j])
        )
        assert np.all(np.isnan(fused[~present, j]))


def test_a_gap_only_predicts_and_a_missing_gyro_updates_with_the_others(clean):
    gapped, rows, cells = _with_gaps(clean)
    r = _fuse(gapped)
    model = r.vg1_model
    _, states, _ = filterpy_with_gaps(model, r.fused)
    expected = np.where(np.isfinite(r.fused).any(axis=1), states[:, -1], np.nan)
    scale = np.nanstd(expected[1000:])
    np.testing.assert_allclose(r.vg1, expected, rtol=0, atol=1e-9 * scale)


def test_data_without_gaps_run_the_fast_path_unchanged(clean, monkeypatch):
    r = _fuse(clean)
    assert r.missing_rows == 0 and r.missing_cells == 0
    assert np.all(np.isfinite(r.vg1)) and np.all(np.isfinite(r.vg2))


def test_streaming_fusion_equals_the_batch_computation(clean, monkeypatch):
    r = _fuse(clean)
    rows = {}
    monkeypatch.setattr(pipeline, "MIN_PARTIAL_BLOCK", 50)
    monkeypatch.setattr(pipeline, "PARTIALS_PER_FILTER", 97)  # blocks of 124 samples

    def collect(start, columns):
        rows[start] = columns["vg2"].copy()

    small = _fuse(clean, on_rows=collect)
    assert len(rows) == 97
    np.testing.assert_array_equal(np.concatenate([rows[k] for k in sorted(rows)]), small.vg2)
    outputs = ("vg1", "vg2", "mean", "mean_lowpass", "weighted_mean_lowpass", "full_model")

    def get(result, key):
        return getattr(result, key) if key in ("vg1", "vg2", "mean") else result.outputs[key]

    for key in outputs:
        x, y = get(small, key), get(r, key)
        assert np.max(np.abs(x - y)) <= 1e-9 * np.std(y[1200:]), key
    # the batch references: filterpy's textbook loop for a VG, one lfilter call for the low-pass
    batch = filterpy_with_gaps(r.vg2_model, r.fused)[1][:, -1]  # no gaps here: the plain loop
    assert np.max(np.abs(small.vg2 - batch)) <= 1e-9 * np.std(batch[1200:])
    a = r.comparison.lowpass_alpha
    mean = r.fused.mean(axis=1)
    start = mean[: round((2 - a) / a)].mean()  # the steady state: SteadyLowPass
    lowpassed = lfilter([a], [1, a - 1], mean, zi=[(1 - a) * start])[0]
    assert np.max(np.abs(small.outputs["mean_lowpass"] - lowpassed)) <= 1e-9 * np.std(lowpassed[1200:])


def test_arma_fit_takes_the_gaps_of_its_series():
    rng = np.random.default_rng(5)
    x = lfilter([1.0, 0.4], [1.0, -0.6, 0.2], rng.normal(size=60_000))
    gapped = x.copy()
    gapped[10_000:10_300] = np.nan
    gapped[rng.choice(60_000, 40, replace=False)] = np.nan
    whole, holes = fit_ls(x), fit_ls(gapped)
    np.testing.assert_allclose(holes.ar, whole.ar, atol=0.02)
    np.testing.assert_allclose(holes.ma, whole.ma, atol=0.02)
    np.testing.assert_allclose(holes.ar, (0.6, -0.2), atol=0.03)
    assert holes.sigma2 == pytest.approx(1.0, rel=0.03)


def test_arma_fit_of_a_long_series_uses_a_bounded_sample(monkeypatch):
    rng = np.random.default_rng(6)
    x = lfilter([1.0, 0.4], [1.0, -0.6, 0.2], rng.normal(size=200_000))
    monkeypatch.setattr(arma_module, "LS_MAX_SAMPLES", 32_000)
    sample = arma_module.bounded_sample(x)
    assert np.isfinite(sample).sum() == 32_000 and np.isnan(sample).sum() == arma_module.SAMPLE_BLOCKS - 1
    assert sample[0] == x[0] and sample[-1] == x[-1]  # evenly spaced over the whole record
    fit = fit_ls(x)
    np.testing.assert_allclose(fit.ar, (0.6, -0.2), atol=0.05)


def test_maximum_likelihood_fit_reports_progress_and_cancels():
    rng = np.random.default_rng(7)
    x = lfilter([1.0, 0.3], [1.0, -0.5], rng.normal(size=4_000))
    seen = []
    fit_mle(x, 1, 1, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and len(seen) > 3

    def cancel(fraction):
        if fraction > 0:
            raise Cancelled()

    with pytest.raises(Cancelled):
        fit_arma(x, (1, 1), "mle", progress=cancel)
