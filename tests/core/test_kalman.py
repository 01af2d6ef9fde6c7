"""The Kalman filter: equal to filterpy's textbook filter (before and after the gain converges), streaming
equal to batch, sound over 10^7 steps."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter
from filterpy_reference import filterpy_with_gaps
from scipy.linalg import block_diag

from vgyro_gui.core.kalman.fast import GAIN_TOLERANCE, FilterEngine, RiccatiMap
from vgyro_gui.core.kalman.filter import LATCH_STEPS, LinearGaussianModel, StreamingFilter, run_filter

PERIOD = 0.01  # s
# The paper's ARMA(2,1) in the contract's sign convention.
M1, M2, R1, SIGMA2 = 0.66177, 0.32011, 0.62258, 2.60829e-8


def _noise(process_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray, float]:
    """Paper-like RRW (Q') and ARW (R) covariances in (deg/s)^2 units, and omega_var; ``process_scale``
    multiplies the process noises (larger: the gain converges sooner)."""
    K = np.array([52.0, 80.0, 120.0]) / 3600**1.5  # deg/h^1.5 -> deg/s^1.5
    N = np.array([0.31, 0.33, 0.36]) / 60  # deg/h^0.5 -> deg/s^0.5
    omega_var = (1e-4) ** 2 / PERIOD**2  # per-step std of omega's move: 1e-4 deg/s
    return process_scale * np.diag(K**2 / PERIOD), np.diag(N**2 / PERIOD), process_scale * omega_var


def conventional_matrices(P0_scale: float = 1e-4, process_scale: float = 1.0) -> LinearGaussianModel:
    """The paper's Eq. 7-12 for three gyros: state [b1, b2, b3, omega]."""
    rrw, arw, omega_var = _noise(process_scale)
    return LinearGaussianModel(
        F=np.eye(4),
        G=PERIOD * np.eye(4),
        Q=block_diag(rrw, omega_var),
        H=np.hstack([np.eye(3), np.ones((3, 1))]),
        R=arw,
        x0=np.zeros(4),
        P0=P0_scale * np.eye(4),
    )


def arma_matrices(P0_scale: float = 1e-4, process_scale: float = 1.0) -> LinearGaussianModel:
    """The paper's Eq. 21-25: state [b1, b2, b3, x_t, x_t-1, omega]."""
    rrw, arw, omega_var = _noise(process_scale)
    F = np.eye(6)
    F[3:, 3:] = [[M1, 1, 0], [M2, 0, 0], [0, 0, 1]]
    G = np.zeros((6, 6))
    G[:3, :3] = PERIOD * np.eye(3)
    G[3:, 3:] = [[1, 0, 0], [R1, 0, 0], [0, 0, PERIOD]]
    return LinearGaussianModel(
        F=F,
        G=G,
        Q=block_diag(rrw, process_scale * SIGMA2, process_scale * SIGMA2, omega_var),
        H=np.hstack([np.eye(3), np.tile([1.0, 0.0, 1.0], (3, 1))]),
        R=arw,
        x0=np.zeros(6),
        P0=P0_scale * np.eye(6),
    )


def gyro_data(samples: int, seed: int = 0) -> np.ndarray:
    """Three gyros: white ARW noise, a common slow rate and a per-gyro random-walk bias (deg/s)."""
    rng = np.random.default_rng(seed)
    _, arw, _ = _noise()
    white = rng.normal(size=(samples, 3)) * np.sqrt(np.diag(arw))
    common = 1e-4 * np.cumsum(rng.normal(size=(samples, 1)), axis=0)
    bias = 2e-6 * np.cumsum(rng.normal(size=(samples, 3)), axis=0) + [0.01, -0.02, 0.005]
    return white + common + bias


def filterpy_filter(model: LinearGaussianModel, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The textbook reference: filterpy's predict() then update() per sample. Returns the states, the
    final covariance and the variances after every sample."""
    kf = KalmanFilter(dim_x=model.n_states, dim_z=model.n_obs)
    kf.F, kf.Q, kf.H, kf.R = model.F.copy(), model.state_noise.copy(), model.H.copy(), model.R.copy()
    kf.x, kf.P = model.x0.copy(), model.P0.copy()
    states = np.empty((Z.shape[0], model.n_states))
    variances = np.empty((Z.shape[0], model.n_states))
    for k, z in enumerate(Z):
        kf.predict()
        kf.update(z)
        states[k] = kf.x
        variances[k] = np.diag(kf.P)
    return states, kf.P, variances


def relative_difference(x: np.ndarray, reference: np.ndarray) -> float:
    """Max absolute difference over the standard deviation of each state, worst state."""
    return float(np.max(np.abs(x - reference).max(axis=0) / reference.std(axis=0)))


def exact_steps(model: LinearGaussianModel, Z: np.ndarray) -> int:
    """How many samples of one block the engine filters with their own gain (the rest: converged gain)."""
    return FilterEngine(model).block(model.x0, model.P0, Z).exact_steps


def assert_equals_filterpy(model: LinearGaussianModel, Z: np.ndarray) -> None:
    result = run_filter(model, Z)
    states, P, variances = filterpy_filter(model, Z)
    assert result.x.shape == (Z.shape[0], model.n_states)
    assert result.innovations.shape == Z.shape
    assert relative_difference(result.x, states) < 1e-9
    np.testing.assert_allclose(result.P, P, rtol=1e-9, atol=1e-12 * np.abs(P).max())
    np.testing.assert_allclose(result.P_diag, variances, rtol=1e-9)
    predicted = np.vstack([model.x0, result.x[:-1]]) @ model.F.T @ model.H.T
    np.testing.assert_allclose(result.innovations, Z - predicted, atol=1e-14)


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_run_filter_equals_filterpy_during_the_gain_transient(make_model):
    model, Z = make_model(), gyro_data(3000)
    assert exact_steps(model, Z) == 3000  # the gain is still settling: every sample has its own
    assert_equals_filterpy(model, Z)


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_run_filter_equals_filterpy_with_the_converged_gain(make_model):
    """Larger process noise: the gain converges within ~3500 samples and the rest runs time-invariant."""
    model, Z = make_model(process_scale=1e4), gyro_data(8000, seed=4)
    assert exact_steps(model, Z) < 4000
    assert_equals_filterpy(model, Z)


def test_run_filter_equals_filterpy_on_a_long_record_of_the_paper_model():
    """50,000 samples of the paper's ARMA model: the gain converges after ~45,000 (to its rounding
    noise, GAIN_TOLERANCE) while the covariance keeps growing."""
    model, Z = arma_matrices(), gyro_data(50_000, seed=5)
    assert 30_000 < exact_steps(model, Z) < 50_000
    assert_equals_filterpy(model, Z)


def test_filter_fuses_towards_the_common_rate():
    """A check on meaning, not only equality: omega follows the common rate, better than one gyro."""
    model = conventional_matrices()
    rng = np.random.default_rng(3)
    truth = 0.05 * np.sin(np.linspace(0, 4 * np.pi, 20_000))
    Z = truth[:, None] + rng.normal(size=(20_000, 3)) * np.sqrt(np.diag(model.R))
    omega = run_filter(model, Z).x[2000:, 3]
    assert np.std(omega - truth[2000:]) < 0.5 * np.std(Z[2000:, 0] - truth[2000:])


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_streaming_equals_batch_for_any_split(make_model):
    model = make_model()
    Z = gyro_data(2500, seed=1)
    batch = run_filter(model, Z).x
    rng = np.random.default_rng(2)
    cuts = np.sort(rng.choice(np.arange(1, 2500), size=12, replace=False))
    stream = StreamingFilter(model)
    blocks = [stream.update(part) for part in np.split(Z, cuts)]
    blocks.append(stream.update(Z[:0]))  # an empty block is fine
    assert relative_difference(np.concatenate(blocks), batch) < 1e-10
    assert stream.samples == 2500
    single = StreamingFilter(model)
    one_by_one = np.concatenate([single.update(Z[k : k + 1]) for k in range(300)])
    assert relative_difference(one_by_one, batch[:300]) < 1e-10


def test_streaming_equals_batch_across_the_switch_to_the_converged_gain():
    """Each block decides on its own where the gain has converged; the states agree however it is cut."""
    model = arma_matrices(process_scale=1e4)
    Z = gyro_data(8000, seed=6)
    batch = run_filter(model, Z).x
    stream = StreamingFilter(model)
    cuts = np.sort(np.random.default_rng(7).choice(np.arange(1, 8000), size=9, replace=False))
    streamed = np.concatenate([stream.update(part) for part in np.split(Z, cuts)])
    assert relative_difference(streamed, batch) < 1e-10


def test_a_stream_of_short_blocks_switches_to_the_converged_gain_and_still_equals_batch():
    """Live blocks (10 samples at 1 kHz) never hold LATCH_STEPS of their own: the samples since the start
    count, so the stream reaches the cheap converged path; a gap sends it back to the exact engine."""
    model = arma_matrices(process_scale=1e4)
    Z = gyro_data(20_000, seed=8)
    batch = run_filter(model, Z).x
    stream = StreamingFilter(model)
    streamed = []
    for start in range(0, 20_000, 10):
        streamed.append(stream.update(Z[start : start + 10]))
        if start + 10 < LATCH_STEPS:
            assert not stream.on_converged_gain
    assert stream.on_converged_gain
    assert relative_difference(np.concatenate(streamed), batch) < 1e-10
    gap = Z[:10].copy()
    gap[3] = np.nan
    stream.update(gap)
    assert not stream.on_converged_gain


def test_riccati_map_composition_equals_stepping():
    model = arma_matrices()
    step = RiccatiMap.one_step(model)
    X = model.F @ model.P0 @ model.F.T + model.state_noise
    stepped = X
    for _ in range(37):
        stepped = step.apply(stepped)
    np.testing.assert_allclose(FilterEngine(model).advance(X, 37), stepped, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_covariance_stays_symmetric_psd_over_ten_million_steps(make_model):
    """10^7 steps through the engine's long-range path (the chunk-start map), then 4096 Joseph steps."""
    model = make_model()
    engine = FilterEngine(model)
    X = model.F @ model.P0 @ model.F.T + model.state_noise
    for _ in range(100):
        X = engine.advance(X, 100_000)
        eigenvalues = np.linalg.eigvalsh(X)
        assert eigenvalues.min() > -1e-12 * eigenvalues.max()
    # The unobservable direction (bias sum against omega) keeps growing, but the gain has settled:
    # the gain after 10^7 steps equals the one after 10^5 steps of the batch engine.
    K_late = X @ model.H.T @ np.linalg.inv(model.H @ X @ model.H.T + model.R)
    X_first = model.F @ model.P0 @ model.F.T + model.state_noise
    gains, _ = engine.riccati_pass(engine.chunk_starts(X_first, 8, 391), 256)  # 100,096 Joseph steps
    K_early = gains[99_999 % 256, 99_999 // 256]
    np.testing.assert_allclose(K_late, K_early, rtol=1e-7, atol=1e-9 * np.abs(K_early).max())
    # Joseph-form steps from that far-out covariance stay symmetric positive definite.
    P_far = engine.joseph(X, engine.gains(X[None])[0])
    assert np.all(engine.variances(P_far, 4096) > 0)
    P = engine.block(np.zeros(model.n_states), P_far, np.zeros((4096, 3))).P
    np.testing.assert_array_equal(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0


def test_constant_gain_replaces_only_gains_within_tolerance():
    """Every gain the engine replaced (after exact_steps) is within GAIN_TOLERANCE of the last one."""
    model = arma_matrices(process_scale=1e4)
    engine = FilterEngine(model)
    exact = engine.block(model.x0, model.P0, np.zeros((8000, 3))).exact_steps
    X_first = model.F @ model.P0 @ model.F.T + model.state_noise
    gains = engine.riccati_pass(X_first[None], 8000)[0][:, 0]
    scale = np.abs(gains[-1]).max(axis=1, keepdims=True)
    deviation = (np.abs(gains - gains[-1]) / scale).max(axis=(1, 2))
    assert 0 < exact < 4000
    assert deviation[exact:].max() <= GAIN_TOLERANCE
    assert deviation[exact - 32 : exact].max() > GAIN_TOLERANCE  # not later than needed (chunks of 32)


def test_invalid_shapes_are_named():
    model = conventional_matrices()
    with pytest.raises(ValueError, match="Q must have shape"):
        LinearGaussianModel(model.F, model.G, np.eye(3), model.H, model.R, model.x0, model.P0)
    with pytest.raises(ValueError, match="R must be positive definite"):
        LinearGaussianModel(model.F, model.G, model.Q, model.H, np.zeros((3, 3)), model.x0, model.P0)
    with pytest.raises(ValueError, match=r"Z must have shape \(N, 3\)"):
        run_filter(model, np.zeros((10, 2)))
    with pytest.raises(ValueError, match="read-only"):
        model.F[0, 0] = 2.0


def _with_gaps(Z: np.ndarray) -> np.ndarray:
    Z = Z.copy()
    Z[400:460] = np.nan  # no gyro
    Z[900] = np.nan
    Z[1200, 1] = Z[1500, 0] = Z[1501, 2] = np.nan  # one gyro
    Z[-1] = np.nan
    return Z


@pytest.mark.parametrize("make_model", [conventional_matrices, arma_matrices])
def test_missing_measurements_predict_or_update_with_the_gyros_present(make_model):
    model = make_model()
    Z = _with_gaps(gyro_data(3000, seed=4))
    _, expected, _ = filterpy_with_gaps(model, Z)
    stream = StreamingFilter(model)
    got = np.concatenate([stream.update(Z[a : a + 700]) for a in range(0, 3000, 700)])
    assert relative_difference(got, expected) < 1e-9
    assert relative_difference(run_filter(model, Z).x, expected) < 1e-9


@pytest.mark.parametrize("gaps", [False, True])
def test_rts_smoother_equals_filterpy(gaps, monkeypatch):
    from vgyro_gui.core.kalman import smoother

    model = conventional_matrices()
    Z = gyro_data(3000, seed=6)
    Z = _with_gaps(Z) if gaps else Z
    kf, xs, Ps = filterpy_with_gaps(model, Z)
    expected, _, _, _ = kf.rts_smoother(xs, Ps)
    monkeypatch.setattr(smoother, "SEGMENT", 700)  # several blocks, backward across their edges
    got = smoother.rts_smooth(model, Z)
    assert relative_difference(got, expected) < 1e-9
    np.testing.assert_array_equal(smoother.rts_smooth(model, Z, [-1])[:, 0], got[:, -1])


def test_converged_gain_is_the_gain_of_a_long_run():
    from vgyro_gui.core.kalman.response import common_input_response, converged_gain, filter_bandwidth_hz

    model = conventional_matrices(process_scale=1e4)
    K = converged_gain(model)
    X = FilterEngine(model).advance(FilterEngine(model).predicted(model.P0), 1 << 16)
    np.testing.assert_allclose(FilterEngine(model).gains(X[None])[0], K, rtol=0, atol=1e-9 * np.abs(K).max())
    # the response from a common rate: unity-ish at DC for this fast filter, and a -3 dB point
    bw = filter_bandwidth_hz(model, 1 / PERIOD)
    gains = np.abs(common_input_response(model, np.array([0.0, bw]), 1 / PERIOD))
    assert gains[1] / gains[0] == pytest.approx(2**-0.5, rel=1e-6)
