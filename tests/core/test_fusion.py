"""The paper's two virtual-gyroscope models, element by element, and the pipeline on Eq. 20 data."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter
from scipy.linalg import solve_discrete_lyapunov

from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.fusion.arma import select_order
from vgyro_gui.core.fusion.models import (
    arma_model,
    arma_state_matrices,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)
from vgyro_gui.core.fusion.pipeline import FusionOptions, estimate_terms, fuse, partial_blocks
from vgyro_gui.core.kalman.filter import SEGMENT, run_filter
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.core.simulation.paper_array import (
    PAPER_AR,
    PAPER_CORRELATION,
    PAPER_MA,
    PAPER_SIGMA2,
    arma_residual,
    simulate_paper_array,
    turntable_profile,
)
from vgyro_gui.errors import DataError

T = 0.01
M1, M2, R1, S2 = 0.66177, 0.32011, 0.62258, 2.60829e-8
RHO = np.array([[1.0, -1.0582e-4, 1.6087e-3], [-1.0582e-4, 1.0, 1.3325e-2], [1.6087e-3, 1.3325e-2, 1.0]])
K = [52.323, 120.310, 61.357]  # deg/h^1.5
N = [0.355, 0.315, 0.314]  # deg/h^0.5


def _covs() -> tuple[np.ndarray, np.ndarray]:
    return rrw_covariance(K, RHO, T), arw_covariance(N, RHO, T)


def test_units_of_q_prime_and_r():
    q_prime, r = _covs()
    k1 = 52.323 / 3600.0**1.5  # deg/s^1.5
    n2 = 0.315 / 60.0  # deg/s^0.5
    # one step of b_1 (Gamma = T) has variance K^2 T
    assert T**2 * q_prime[0, 0] == pytest.approx(k1**2 * T, rel=1e-12)
    assert q_prime[0, 1] == pytest.approx(RHO[0, 1] * k1 * 120.310 / 3600.0**1.5 / T, rel=1e-12)
    assert r[1, 1] == pytest.approx(n2**2 / T, rel=1e-12)
    assert r[1, 2] == pytest.approx(RHO[1, 2] * n2 * 0.314 / 60.0 / T, rel=1e-12)
    with_q = arw_covariance(N, RHO, T, quantization_deg=[0.001, 0.002, 0.0])
    assert with_q[1, 1] - r[1, 1] == pytest.approx(2 * 0.002**2 / T**2, rel=1e-12)
    assert with_q[0, 1] == r[0, 1] and with_q[2, 2] == r[2, 2]


def test_omega_std_is_the_per_step_move():
    assert T**2 * omega_var_from_std(3e-5, T) == pytest.approx((3e-5) ** 2, rel=1e-12)


def test_conventional_model_is_eq_7_to_12():
    q_prime, r = _covs()
    ov = omega_var_from_std(1e-4, T)
    m = conventional_model(q_prime, r, ov, T)
    np.testing.assert_array_equal(m.F, np.eye(4))
    np.testing.assert_array_equal(m.G, T * np.eye(4))
    np.testing.assert_array_equal(m.H, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]])
    np.testing.assert_array_equal(m.Q[:3, :3], q_prime)
    assert m.Q[3, 3] == ov and not m.Q[3, :3].any() and not m.Q[:3, 3].any()
    np.testing.assert_array_equal(m.R, r)
    assert not m.x0.any()


def test_arma_model_is_eq_21_to_25():
    q_prime, r = _covs()
    ov = omega_var_from_std(1e-4, T)
    m = arma_model(q_prime, r, ov, T, (M1, M2), (R1,), S2)
    f = np.zeros((6, 6))
    f[:3, :3] = np.eye(3)
    f[3:, 3:] = [[M1, 1, 0], [M2, 0, 0], [0, 0, 1]]
    g = np.zeros((6, 6))
    g[:3, :3] = T * np.eye(3)
    g[3:, 3:] = [[1, 0, 0], [R1, 0, 0], [0, 0, T]]
    h = np.hstack([np.eye(3), np.tile([1.0, 0.0, 1.0], (3, 1))])
    q = np.zeros((6, 6))
    q[:3, :3] = q_prime
    q[3, 3] = q[4, 4] = S2
    q[5, 5] = ov
    for name, expected in (("F", f), ("G", g), ("H", h), ("Q", q), ("R", r)):
        np.testing.assert_array_equal(getattr(m, name), expected, err_msg=name)


def test_other_arma_orders_use_the_observable_canonical_form():
    f, g = arma_state_matrices((0.5, -0.2, 0.1), (0.3, 0.4, -0.1))  # ARMA(3, 3): 4 states
    np.testing.assert_array_equal(f, [[0.5, 1, 0, 0], [-0.2, 0, 1, 0], [0.1, 0, 0, 1], [0, 0, 0, 0]])
    np.testing.assert_array_equal(g, [1, 0.3, 0.4, -0.1])
    # the first state follows the ARMA recursion: impulse response = psi weights of the ARMA
    psi = [g[0]]
    s = g.copy()
    for _ in range(5):
        s = f @ s
        psi.append(s[0])
    ar, ma = [0.5, -0.2, 0.1], [0.3, 0.4, -0.1]
    expected = []
    for j in range(6):
        v = (1.0 if j == 0 else 0.0) + (ma[j - 1] if 1 <= j <= 3 else 0.0)
        v += sum(ar[i] * expected[j - 1 - i] for i in range(3) if j - 1 - i >= 0)
        expected.append(v)
    np.testing.assert_allclose(psi, expected, rtol=1e-12)
    q_prime, r = _covs()
    m = arma_model(q_prime, r, 1e-4, T, (0.9,), (), 1e-8)  # ARMA(1, 0): one ARMA state
    assert m.F.shape == (5, 5) and m.F[3, 3] == 0.9
    np.testing.assert_array_equal(m.H[:, 3:], np.ones((3, 2)))


def test_any_number_of_gyros_and_two_is_the_minimum():
    rho = np.eye(4)
    m = conventional_model(rrw_covariance([50] * 4, rho, T), arw_covariance([0.3] * 4, rho, T), 1.0, T)
    assert m.H.shape == (4, 5)
    with pytest.raises(DataError, match="n >= 2"):
        conventional_model(np.eye(1), np.eye(1), 1.0, T)
    with pytest.raises(DataError, match="one row per gyro"):
        conventional_model(np.eye(3), np.eye(2), 1.0, T)
    with pytest.raises(DataError, match="omega_var"):
        conventional_model(np.eye(2), np.eye(2), -1.0, T)


@pytest.mark.parametrize("kind", ["conventional", "arma"])
def test_run_filter_on_these_models_equals_filterpy(kind):
    q_prime, r = _covs()
    ov = omega_var_from_std(1e-3, T)
    if kind == "conventional":
        m = conventional_model(q_prime, r, ov, T)
    else:
        m = arma_model(q_prime, r, ov, T, (M1, M2), (R1,), S2)
    z = np.random.default_rng(3).standard_normal((400, 3)) * 0.06
    kf = KalmanFilter(dim_x=m.F.shape[0], dim_z=3)
    kf.x, kf.P, kf.F, kf.H, kf.R = m.x0.copy(), m.P0.copy(), m.F, m.H, m.R
    kf.Q = m.G @ m.Q @ m.G.T
    ref = np.empty((len(z), m.F.shape[0]))
    for k, zk in enumerate(z):
        kf.predict()
        kf.update(zk)
        ref[k] = kf.x
    got = run_filter(m, z).x
    scale = ref.std(axis=0)
    assert np.max(np.abs(got - ref) / scale) < 1e-9


# --- the pipeline on the paper's Eq. 20 data -------------------------------------------------------


@pytest.fixture(scope="module")
def paper_6000():
    return {seed: simulate_paper_array(6000, seed=seed) for seed in (11, 12, 13)}


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_defaults_vg1_beats_the_mean_and_vg2_is_no_worse_at_6000(paper_6000, seed):
    r = fuse(paper_6000[seed], 100.0)
    assert r.vg1_std < r.mean_std
    assert r.vg2_std <= 1.02 * r.vg1_std
    assert r.ratio == pytest.approx(r.vg1_std / r.vg2_std)
    assert r.warmup_samples == 600
    assert r.arma.order == (2, 1) and r.arma.stationary


@pytest.mark.parametrize("seed", [21, 22])
def test_defaults_hold_at_60000(seed):
    r = fuse(simulate_paper_array(60_000, seed=seed), 100.0, options=FusionOptions(dynamic=False))
    assert r.vg1_std < r.mean_std
    assert r.vg2_std <= 1.02 * r.vg1_std
    assert r.dynamic is None


def test_outputs_are_the_omega_states_and_metrics_skip_the_warm_up(paper_6000):
    r = fuse(paper_6000[11], 100.0, options=FusionOptions(warmup_fraction=0.25, dynamic=False))
    # the filters run in blocks of 2,000 (partial_blocks): one run_filter call over the whole record
    # differs by the batch engine's tolerance, 1e-9 of the state's std (measured up to 8e-11 here)
    for got, model in ((r.vg1, r.vg1_model), (r.vg2, r.vg2_model)):
        whole = run_filter(model, r.fused).x[:, 3 if model is r.vg1_model else 5]
        np.testing.assert_allclose(got, whole, rtol=0, atol=1e-9 * np.std(whole[1500:]))
    assert partial_blocks(6000) == [(0, 2000), (2000, 4000), (4000, 6000)]
    assert len(partial_blocks(90_000)) == 16 and partial_blocks(2_000_000)[0] == (0, SEGMENT)
    assert r.warmup_samples == 1500
    assert r.vg1_std == pytest.approx(np.std(r.vg1[1500:]))
    assert r.single_std[0] == pytest.approx(np.std(r.fused[1500:, 0]))
    assert set(r.allan) == {"gyro1", "gyro2", "gyro3", "mean", "vg1", "vg2", *r.outputs}
    assert set(r.outputs) == {"mean_lowpass", "weighted_mean_lowpass", "full_model"}  # no --smooth


def test_unidentified_terms_fall_back_to_their_upper_bound(paper_6000):
    # 60 s of data cannot resolve the rate random walk: its 2-sigma upper bound is used and said so
    r = fuse(paper_6000[12], 100.0, options=FusionOptions(dynamic=False))
    for t in r.terms:
        assert t.sources["N"] == "fit" and t.sources["Q"] == "fit"
        assert t.sources["K"] == "upper bound"
    k_min = min(t.K_deg_h15 for t in r.terms) / 3600.0**1.5
    assert r.omega_std == pytest.approx(k_min * np.sqrt(0.01))


def test_dynamic_check_shows_the_lag_of_the_static_default(paper_6000):
    slow = fuse(paper_6000[13], 100.0).dynamic
    fast = fuse(paper_6000[13], 100.0, options=FusionOptions(omega_std=0.1)).dynamic
    # the static default follows no real motion; a fast omega does, at a price in static 1-sigma
    assert slow.vg1_rms > 10 * slow.mean_rms
    assert fast.vg1_rms < slow.vg1_rms / 10
    assert slow.single_rms[0] == pytest.approx(np.std(paper_6000[13][:, 0]), rel=0.05)


def test_turntable_profile():
    p = turntable_profile(9600, 100.0)
    assert p.shape == (9600,)
    assert np.all(p[:600] == 0) and np.all(p[600:1200] == 10) and np.all(p[1200:1800] == -5)
    assert np.max(np.abs(p[3000:3600])) == pytest.approx(10, rel=1e-3)
    np.testing.assert_array_equal(p[4800:], p[:4800])


def test_paper_array_has_one_common_arma_residual():
    with_arma = simulate_paper_array(2000, seed=5)
    without = simulate_array(PAPER_PRESET, 2000, 100.0, seed=5, correlation=PAPER_CORRELATION)
    common = with_arma - without
    np.testing.assert_allclose(common[:, 1], common[:, 0], atol=1e-15)
    np.testing.assert_allclose(common[:, 2], common[:, 0], atol=1e-15)
    assert np.std(common) > 5e-4  # the paper's residual: about 1.2e-3 deg/s
    np.testing.assert_array_equal(simulate_paper_array(2000, seed=5, residual_sigma2=0.0), without)
    x = arma_residual(400_000, PAPER_AR, PAPER_MA, PAPER_SIGMA2, np.random.default_rng(1))
    f_a, g_a = arma_state_matrices(PAPER_AR, PAPER_MA)
    theory = solve_discrete_lyapunov(f_a, PAPER_SIGMA2 * np.outer(g_a, g_a))[0, 0]
    assert np.var(x) == pytest.approx(theory, rel=0.1)


def test_progress_and_cancellation(paper_6000):
    seen = []
    fuse(paper_6000[11], 100.0, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)

    def cancel(fraction):
        if fraction > 0.3:
            raise Cancelled

    with pytest.raises(Cancelled):
        fuse(paper_6000[11], 100.0, progress=cancel)


def test_fusion_needs_two_gyros_and_enough_samples():
    with pytest.raises(DataError, match="at least 2 gyros"):
        fuse(np.zeros((1000, 1)), 100.0)
    with pytest.raises(DataError, match="at least 256 samples"):
        fuse(np.zeros((50, 3)), 100.0)


# --- what the Fusion tab asks of the pipeline: partial outputs, given terms and rho, ARMA by BIC -----


@pytest.fixture(scope="module")
def paper_terms(paper_6000):
    return estimate_terms(paper_6000[11], 100.0)


def test_on_partial_streams_the_outputs_and_changes_nothing_but_rounding(paper_6000, paper_terms):
    data, opts = paper_6000[11], FusionOptions(dynamic=False)
    plain = fuse(data, 100.0, options=opts, terms=paper_terms)
    seen, progress = [], []

    def on_partial(p):
        vg2 = None if p.vg2 is None else p.vg2.copy()
        seen.append((p.stage, p.vg1.copy(), vg2, p))

    r = fuse(data, 100.0, options=opts, terms=paper_terms, progress=progress.append, on_partial=on_partial)
    assert [(stage, v1.size) for stage, v1, _, _ in seen] == [("vg1", n) for n in (2000, 4000, 6000)] + [
        ("vg2", 6000)
    ] * 3
    assert [v2.size for stage, _, v2, _ in seen if stage == "vg2"] == [2000, 4000, 6000]
    # each partial is the final output's beginning (read-only, never changed later), on the same data
    for _, v1, v2, p in seen:
        np.testing.assert_array_equal(v1, r.vg1[: v1.size])
        assert v2 is None or np.array_equal(v2, r.vg2[: v2.size])
        assert p.fused is r.fused and p.warmup_samples == 600 and p.rate_hz == 100.0
        assert not p.vg1.flags.writeable and (p.vg2 is None or not p.vg2.flags.writeable)
    assert progress == sorted(progress) and progress[-1] == 1.0
    # watching changes nothing: the filters run in the same blocks either way
    for key in ("vg1", "vg2", "mean"):
        np.testing.assert_array_equal(getattr(r, key), getattr(plain, key))
    assert (r.vg1_std, r.vg2_std, r.ratio, r.arma.ar) == (
        plain.vg1_std,
        plain.vg2_std,
        plain.ratio,
        plain.arma.ar,
    )
    assert r.single_std == plain.single_std and r.mean_std == plain.mean_std


def test_given_terms_and_correlation_are_used_as_given_and_checked(paper_6000, paper_terms):
    data, opts = paper_6000[11], FusionOptions(dynamic=False)
    computed = fuse(data, 100.0, options=opts, terms=paper_terms)
    assert not computed.correlation_given
    # the paper's rho: the drift after the cubic detrend (computed once, from the data as fused)
    np.testing.assert_allclose(computed.correlation, correlation_matrix(data, 3), rtol=0, atol=1e-14)
    # the computed values handed back in give the same run, bit for bit
    again = fuse(data, 100.0, options=opts, terms=computed.terms, correlation=computed.correlation)
    np.testing.assert_array_equal(again.vg2, computed.vg2)
    assert again.correlation_given and again.terms == computed.terms
    edited = (replace(computed.terms[0], K_deg_h15=10.0, sources={"N": "fit", "K": "edited", "Q": "fit"}),)
    r = fuse(data, 100.0, options=opts, terms=edited + computed.terms[1:], correlation=np.eye(3))
    assert r.terms[0].K_deg_h15 == 10.0 and r.terms[0].sources["K"] == "edited"
    np.testing.assert_array_equal(r.correlation, np.eye(3))
    assert r.vg1_model.R[0, 1] == 0.0 and r.vg1_std != computed.vg1_std
    not_psd = np.array([[1.0, 0.9, -0.9], [0.9, 1.0, 0.9], [-0.9, 0.9, 1.0]])
    with pytest.raises(DataError, match="positive semi-definite"):
        fuse(data, 100.0, options=opts, terms=computed.terms, correlation=not_psd)
    with pytest.raises(DataError, match="3 x 3"):
        fuse(data, 100.0, options=opts, terms=computed.terms, correlation=np.eye(2))
    with pytest.raises(DataError, match="gyro2: N must be a finite number > 0"):
        fuse(
            data,
            100.0,
            options=opts,
            terms=(computed.terms[0], replace(computed.terms[1], N_deg_rh=0.0), computed.terms[2]),
        )
    with pytest.raises(DataError, match="noise terms for 2 gyros"):
        fuse(data, 100.0, options=opts, terms=computed.terms[:2])


def test_arma_order_chosen_by_bic_reports_every_score(paper_6000, paper_terms):
    r = fuse(
        paper_6000[11], 100.0, options=FusionOptions(dynamic=False, arma_selection="bic"), terms=paper_terms
    )
    assert r.arma_selection == "bic" and len(r.arma_scores) == 11  # p <= 3, q <= 2, p + q >= 1
    assert r.arma_scores[r.arma.order] == r.arma.bic and r.arma.stationary and r.arma.invertible
    best, scores = select_order(r.vg1[r.warmup_samples :], method="ls", criterion="bic")
    assert r.arma.order == best.order and r.arma_scores == scores  # on VG1's output after the warm-up
    assert (
        fuse(paper_6000[11], 100.0, options=FusionOptions(dynamic=False), terms=paper_terms).arma_scores == {}
    )
    with pytest.raises(DataError, match="ARMA order selection"):
        fuse(paper_6000[11], 100.0, options=FusionOptions(arma_selection="best"), terms=paper_terms)


def test_dynamic_trace_is_the_first_turntable_cycle_of_the_checked_run(paper_6000, paper_terms):
    r = fuse(paper_6000[11], 100.0, terms=paper_terms)
    trace, w = r.dynamic.trace, r.warmup_samples
    truth = turntable_profile(r.samples, 100.0)
    z = r.fused + truth[:, None]
    shown = slice(w, w + 4800)  # one cycle: 8 segments of 6 s at 100 Hz
    np.testing.assert_array_equal(trace.t, np.arange(r.samples)[shown] / 100.0)
    np.testing.assert_array_equal(trace.truth, truth[shown])
    np.testing.assert_array_equal(trace.mean, z.mean(axis=1)[shown])
    # the run goes beside each filter's own pass (its blocks): the filter's own run to its rounding
    close = 1e-9 * np.std(truth)
    np.testing.assert_allclose(trace.vg1, run_filter(r.vg1_model, z).x[shown, -1], rtol=0, atol=close)
    np.testing.assert_allclose(trace.vg2, run_filter(r.vg2_model, z).x[shown, -1], rtol=0, atol=close)
    assert "trace" not in r.dynamic.to_dict()


def test_a_constant_gyro_is_named(paper_6000):
    data = paper_6000[11].copy()
    data[:, 1] = 0.25
    with pytest.raises(DataError, match=r"^gyro2: the rate is constant over all 6000 samples"):
        fuse(data, 100.0)
    with pytest.raises(DataError, match=r"^rear: the rate is constant"):
        estimate_terms(data, 100.0, names=["front", "rear", "side"])


def test_the_size_check_covers_the_arma_fit():
    # a recording that passes the check must not fail inside the ARMA fit (issue 19: 200-250 samples)
    from vgyro_gui.core.fusion.pipeline import MIN_SAMPLES, FusionOptions, samples_needed

    assert MIN_SAMPLES == samples_needed(FusionOptions())
    rng = np.random.default_rng(3)
    for options in (FusionOptions(), FusionOptions(arma_order=(4, 3), warmup_fraction=0.5)):
        needed = samples_needed(options)
        data = rng.standard_normal((needed, 3)) * 0.01
        result = fuse(data, 100.0, options=options)
        assert result.samples == needed
        with pytest.raises(DataError, match=f"at least {needed} samples"):
            fuse(data[:-1], 100.0, options=options)


def test_a_fusion_that_estimates_its_terms_computes_the_correlation_once(monkeypatch):
    from vgyro_gui.core import analysis as analysis_module
    from vgyro_gui.core.fusion import pipeline
    from vgyro_gui.core.preprocess import detrend

    calls = []

    def counted(module):
        real = module.correlation_matrix
        monkeypatch.setattr(module, "correlation_matrix", lambda *a, **k: calls.append(1) or real(*a, **k))

    counted(analysis_module)
    counted(pipeline)
    data = simulate_array(PAPER_PRESET, 20_000, 100.0, seed=5)
    run = fuse(data, 100.0, options=FusionOptions(dynamic=False, compare=False))
    assert len(calls) == 1  # the noise analysis's, of the same detrended data
    expected = correlation_matrix(detrend(data, 3), None)
    np.testing.assert_allclose(run.correlation, expected, rtol=0, atol=1e-12)
    calls.clear()
    fuse(data, 100.0, options=FusionOptions(dynamic=False, compare=False, detrend_order=2))
    assert len(calls) == 2  # another detrend for the fusion: its own correlation
