"""Bandwidth in Hz: each VG tuned to it by a root find, checked on its frequency response and by a
common sine through the data; the low-passed means and the full-model VG at the same bandwidth."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.fusion.bandwidth import (
    LowPass,
    inverse_variance_weights,
    lowpass_alpha,
    omega_std_for_bandwidth,
)
from vgyro_gui.core.fusion.comparison import SteadyLowPass, frequency_responses
from vgyro_gui.core.fusion.full_model import GM_PEAK_ADEV, GM_PEAK_X, full_model, gauss_markov_fit, gm_adev
from vgyro_gui.core.fusion.models import conventional_model, omega_var_from_std
from vgyro_gui.core.fusion.pipeline import FusionOptions, GyroTermsUsed, fuse
from vgyro_gui.core.kalman.filter import run_filter
from vgyro_gui.core.kalman.response import ZeroDCGain, bandwidth_hz, common_input_response
from vgyro_gui.core.simulation.paper_array import PAPER_CORRELATION, simulate_paper_array
from vgyro_gui.errors import DataError

RATE = 100.0
#: the paper's Table 1 gyros (N deg/h^0.5, K deg/h^1.5, Q deg, B deg/h)
TERMS = tuple(
    GyroTermsUsed(f"gyro{i + 1}", n, k, 0.001, {"N": "fit", "K": "fit", "Q": "fit"}, b)
    for i, (n, k, b) in enumerate(((0.355, 52.3, 11.2), (0.315, 120.3, 9.0), (0.314, 61.4, 10.1)))
)


@pytest.fixture(scope="module")
def data() -> np.ndarray:
    return simulate_paper_array(8000, seed=4)


@pytest.fixture(scope="module", params=[1.0, 5.0, 20.0])
def tuned(request, data):
    hz = request.param
    options = FusionOptions(bandwidth_hz=hz, dynamic=False)
    return hz, fuse(data, RATE, options=options, terms=TERMS, correlation=PAPER_CORRELATION)


def _relative_gain(model, f):
    response = common_input_response(model, np.array([0.0, f]), RATE)
    return abs(response[1]) / abs(response[0])


def test_each_vg_has_the_requested_bandwidth_in_its_frequency_response(tuned):
    hz, r = tuned
    assert r.vg1_bandwidth_hz == pytest.approx(hz, rel=1e-4)
    assert r.vg2_bandwidth_hz == pytest.approx(hz, rel=1e-4)
    assert r.omega_std != r.vg2_omega_std  # each VG has its own omega step
    models = {"vg1": r.vg1_model, "vg2": r.vg2_model, "full_model": r.comparison.full_model}
    for name, model in models.items():
        # independently of the root find: -3 dB lies between 0.95 and 1.05 of the request
        assert _relative_gain(model, 0.95 * hz) > 2**-0.5 > _relative_gain(model, 1.05 * hz), name


def test_a_common_sine_comes_out_of_each_vg_with_the_gain_the_response_predicts(tuned, data):
    hz, r = tuned
    t = np.arange(len(data)) / RATE
    for f in (0.3 * hz, hz, 2.0 * hz):
        sine = 0.5 * np.sin(2 * np.pi * f * t)
        for model in (r.vg1_model, r.vg2_model, r.comparison.full_model):
            out = run_filter(model, r.fused + sine[:, None]).x[:, -1] - run_filter(model, r.fused).x[:, -1]
            late = slice(len(t) // 2, None)  # after the start-up transient
            basis = np.column_stack([np.sin(2 * np.pi * f * t[late]), np.cos(2 * np.pi * f * t[late])])
            a, b = np.linalg.lstsq(basis, out[late], rcond=None)[0]
            measured = np.hypot(a, b) / 0.5
            predicted = abs(common_input_response(model, np.array([f]), RATE)[0])
            assert measured == pytest.approx(predicted, rel=0.01), (f, model.n_states)


def test_the_low_passed_means_have_the_requested_bandwidth(tuned):
    hz, r = tuned
    c = r.comparison
    lowpass = LowPass(hz, RATE)
    assert abs(lowpass.response(np.array([hz]), RATE)[0]) == pytest.approx(2**-0.5, rel=1e-9)
    assert abs(lowpass.response(np.array([0.0]), RATE)[0]) == pytest.approx(1.0, rel=1e-12)
    # measured: a sine at hz through the streamed low-pass (blocks of 777) comes out at -3 dB
    t = np.arange(20_000) / RATE
    sine = np.sin(2 * np.pi * hz * t)
    stream = LowPass(hz, RATE)
    out = np.concatenate([stream.update(sine[i : i + 777]) for i in range(0, len(t), 777)])
    assert np.max(np.abs(out[10_000:])) == pytest.approx(2**-0.5, rel=0.01)
    for key in ("mean_lowpass", "weighted_mean_lowpass", "full_model"):
        assert r.metrics[key].bandwidth_hz == pytest.approx(hz)
    # the outputs are those filters applied to the (weighted) mean, started in their steady state
    plain = SteadyLowPass(hz, RATE).update(r.fused.mean(axis=1))
    np.testing.assert_allclose(r.outputs["mean_lowpass"], plain, rtol=0, atol=1e-12)
    weighted = SteadyLowPass(hz, RATE).update(r.fused @ c.weights)
    np.testing.assert_allclose(r.outputs["weighted_mean_lowpass"], weighted, rtol=0, atol=1e-12)
    responses = frequency_responses(r, np.array([hz]))
    assert responses["mean_lowpass"][0] == pytest.approx(2**-0.5)


def test_lowpass_alpha_solves_the_half_power_equation():
    for hz in (0.01, 1.0, 20.0, 49.0):
        a = lowpass_alpha(hz, RATE)
        d = 2 * np.sin(np.pi * hz / RATE) ** 2  # 1 - cos w
        gain2 = a**2 / (a**2 + 2 * (1 - a) * d)  # |1 - beta e^-jw|^2 = (1 - beta)^2 + 2 beta (1 - cos w)
        assert gain2 == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(DataError, match="Nyquist"):
        lowpass_alpha(50.0, RATE)


def test_inverse_variance_weights_minimise_the_variance():
    R = np.array([[1.0, 0.2, 0.0], [0.2, 2.0, 0.1], [0.0, 0.1, 4.0]])
    w = inverse_variance_weights(R)
    assert w.sum() == pytest.approx(1.0)
    rng = np.random.default_rng(1)
    for _ in range(50):  # any other unbiased weights give a larger variance
        other = w + rng.normal(scale=0.05, size=3)
        other /= other.sum()
        assert other @ R @ other >= w @ R @ w


def test_gauss_markov_state_puts_its_allan_peak_on_the_flicker_floor():
    state = gauss_markov_fit("g", 10.0, 200.0)
    floor = 0.664 * 10.0 / 3600.0
    tau = np.geomspace(1, 10_000, 2001)
    adev = gm_adev(tau, state.sigma, state.tc_s)
    assert tau[np.argmax(adev)] == pytest.approx(200.0, rel=0.01)
    assert adev.max() == pytest.approx(floor, rel=2e-3)
    assert GM_PEAK_X == pytest.approx(1.8926, rel=1e-4) and GM_PEAK_ADEV == pytest.approx(0.61736, rel=1e-4)
    assert gauss_markov_fit("g", None, 200.0).sigma == 0.0


def test_gauss_markov_allan_formula_matches_a_simulated_process():
    rng = np.random.default_rng(0)
    tc, sigma, n = 50.0, 1.0, 400_000
    phi = np.exp(-1.0 / tc)
    from scipy.signal import lfilter

    x = lfilter([1.0], [1.0, -phi], rng.normal(size=n) * sigma * np.sqrt(1 - phi**2))
    m = 95
    c = np.cumsum(np.r_[0.0, x])
    means = (c[m:] - c[:-m]) / m
    adev = np.sqrt(0.5 * np.mean((means[m:] - means[:-m]) ** 2))
    assert adev == pytest.approx(gm_adev(np.array([m]), sigma, tc)[0], rel=0.03)


def test_bandwidth_and_omega_step_are_exclusive(data):
    with pytest.raises(DataError, match="not both"):
        fuse(data, RATE, options=FusionOptions(bandwidth_hz=5.0, omega_std=1e-3), terms=TERMS)
    with pytest.raises(DataError, match="Nyquist"):
        fuse(data, RATE, options=FusionOptions(bandwidth_hz=60.0), terms=TERMS)


@pytest.mark.parametrize("tc_s", [(17.3,) * 4 + (8.66,) * 4, (34.6,) * 8, (2.0, 50.0) * 4])
def test_a_full_model_without_bias_instability_gets_the_conventional_omega_step(tc_s):
    """No gyro's B identified: the Gauss-Markov states are off (s = 0) and the full model is the
    conventional one, so the omega step found for a bandwidth is the conventional model's. The numbers
    are those of an 8-gyro MIMU board at 62.5 Hz (N about 0.1 deg/s per sample, K about 0.002 deg/s^2);
    the real board's own case is in test_fusion_real_gaps."""
    rate, n = 62.5, 8
    period = 1.0 / rate
    arw = np.array([0.086, 0.109, 0.101, 0.108, 0.106, 0.091, 0.101, 0.097])
    krw = np.array([0.0015, 0.0027, 0.0017, 0.0019, 0.0017, 0.0016, 0.0036, 0.0040])
    correlation = np.full((n, n), 0.017) + (1 - 0.017) * np.eye(n)
    arw_cov, rrw_cov = correlation * np.outer(arw, arw), np.diag(krw**2)
    states = [gauss_markov_fit(f"g{i}", None, 1.893 * tc) for i, tc in enumerate(tc_s)]

    def conventional(omega_std: float):
        return conventional_model(rrw_cov, arw_cov, omega_var_from_std(omega_std, period), period)

    def full(omega_std: float):
        return full_model(
            rrw_cov, arw_cov, omega_var_from_std(omega_std, period), period, states, correlation
        )

    hz = 0.00657
    expected, _ = omega_std_for_bandwidth(conventional, hz, rate)
    found, bandwidth = omega_std_for_bandwidth(full, hz, rate)
    assert found == pytest.approx(expected, rel=1e-5)
    assert bandwidth == pytest.approx(hz, rel=1e-5)


def test_a_gain_at_dc_at_rounding_level_has_no_bandwidth():
    with pytest.raises(ZeroDCGain):
        bandwidth_hz(lambda f: np.full(np.size(f), 1e-10 + 0j), 100.0)
    assert bandwidth_hz(lambda f: 1e-6 / (1 + 1j * np.asarray(f) / 2.0), 100.0) == pytest.approx(
        2.0, rel=1e-6
    )


def test_an_omega_step_too_small_to_pass_a_rate_is_refused_saying_so(data):
    with pytest.raises(DataError, match=r"omega step 1e-12 deg/s \(given\) is too small"):
        fuse(data, RATE, options=FusionOptions(omega_std=1e-12, dynamic=False), terms=TERMS)


def test_the_comparison_reaches_a_bandwidth_vg1_has_at_a_step_of_the_search_grid():
    """VG1 given 1e-8 deg/s, a step of the root find's grid, sits on the floor of the bandwidths the
    comparison's full model reaches (the shipped sample recording): found at that step, not refused for
    a rounding below it."""
    from vgyro_gui.assets import resource_path
    from vgyro_gui.core.fusion.recording_input import fuse_recording
    from vgyro_gui.io.loader import load_recording

    recording = load_recording(resource_path("sample_recording.csv"))
    r = fuse_recording(recording, FusionOptions(omega_std=1e-8, dynamic=False))
    assert r.comparison.full_bandwidth_hz == pytest.approx(r.vg1_bandwidth_hz, rel=1e-5)


def test_a_bandwidth_the_full_model_cannot_reach_is_said_as_the_comparisons():
    from vgyro_gui.core.fusion.bandwidth import UnreachableBandwidth
    from vgyro_gui.core.fusion.comparison import build_comparison

    n, rate = 3, 100.0
    eye = np.eye(n)
    states = [gauss_markov_fit(f"g{i}", 10.0, 20.0) for i in range(n)]
    said = r"^the comparison's full-noise-model VG .*: no omega step"
    with pytest.raises(UnreachableBandwidth, match=said):
        build_comparison(1e-9, rate, 1e-8 * eye, 1e-2 * eye, 1e-2 * eye, eye, states)
