"""The paper's two virtual-gyroscope models as Kalman-filter models (public contract).

- :func:`conventional_model`: Eq. 7-12, state ``[b_1 .. b_n, omega]``, Phi = I, Gamma = T I,
  H = [I_n | 1], Q = blkdiag(Q', sigma'^2), R = the angle-random-walk covariance.
- :func:`arma_model`: Eq. 20-25, state ``[b_1 .. b_n, x_t, x_t-1, omega]`` for ARMA(2,1): F's lower
  block [[m1, 1, 0], [m2, 0, 0], [0, 0, 1]], Gamma's lower block [[1, 0, 0], [r1, 0, 0], [0, 0, T]],
  H rows [I_n | 1 0 1], Q = blkdiag(Q', sigma^2, sigma^2, sigma'^2). Other (p, q) use the same
  observable canonical form with r = max(p, q + 1) ARMA states.

Sign convention of the ARMA coefficients: x_t = m1 x_t-1 + m2 x_t-2 + eps_t + r1 eps_t-1, with
``ar = (m1, m2)`` and ``ma = (r1,)`` (the paper's Eq. 19/22, not Eq. 13/16). The second ARMA state is
really m2 x_t-1 + r1 eps_t, so Gamma's zero second ARMA column is right and the second sigma^2 of Q
has no effect; the paper's matrices are kept as they are.

Units (the paper's Eq. 12 mixes them up): with Gamma = T I the driving noises are rate derivatives,
so ``rrw_cov`` (Q') and ``omega_var`` (sigma'^2) are in (deg/s^2)^2 and each step moves b_i by
T^2 Q'_ii = K_i^2 T and omega by T^2 omega_var, in (deg/s)^2. ``arw_cov`` (R) is the per-sample
covariance of the measurement noise, in (deg/s)^2. :func:`rrw_covariance` and :func:`arw_covariance`
build them from the IEEE Std 952 coefficients in their customary units.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vgyro_gui.core.correlation import arw_covariance_per_sample, rrw_covariance_per_step
from vgyro_gui.core.kalman.filter import LinearGaussianModel
from vgyro_gui.errors import DataError


def rrw_covariance(k_deg_h15: Sequence[float], correlation: np.ndarray, period: float) -> np.ndarray:
    """The paper's Q' from the rate-random-walk coefficients and the correlation between gyros.

    Parameters
    ----------
    k_deg_h15 : sequence of float
        K of each gyro in deg/h^1.5 (the customary unit of IEEE Std 952).
    correlation : ndarray, shape (n, n)
        Correlation coefficients rho_ij between the gyros.
    period : float
        Sample period T in s.

    Returns
    -------
    ndarray, shape (n, n)
        Q'_ij = rho_ij K_i K_j / T with K in deg/s^1.5, in (deg/s^2)^2, so that with Gamma = T I each
        step moves b_i by K_i^2 T in (deg/s)^2.
    """
    period = float(period)
    # rrw_covariance_per_step is the per-step increment covariance, K_i K_j rho_ij T = T^2 Q'
    return rrw_covariance_per_step(k_deg_h15, 1.0 / period, correlation) / period**2


def arw_covariance(
    n_deg_rh: Sequence[float],
    correlation: np.ndarray,
    period: float,
    quantization_deg: Sequence[float] | None = None,
) -> np.ndarray:
    """The measurement covariance R from the angle-random-walk (and quantization) coefficients.

    Parameters
    ----------
    n_deg_rh : sequence of float
        N of each gyro in deg/h^0.5.
    correlation : ndarray, shape (n, n)
        Correlation coefficients rho_ij between the gyros.
    period : float
        Sample period T in s.
    quantization_deg : sequence of float, optional
        Q of each gyro in deg. When given, its per-sample rate variance 2 Q_i^2 / T^2 (the integral of
        IEEE Std 952's quantization spectrum 4 Q^2/T sin^2(pi f T) over the band) is added to the
        diagonal: quantization is the ADC of each gyro, independent between gyros.

    Returns
    -------
    ndarray, shape (n, n)
        R_ij = rho_ij N_i N_j / T (+ 2 Q_i^2 / T^2 on the diagonal), N in deg/s^0.5, in (deg/s)^2.
    """
    period = float(period)
    cov = arw_covariance_per_sample(n_deg_rh, 1.0 / period, correlation)
    if quantization_deg is not None:
        q = np.asarray(quantization_deg, dtype=float)
        cov = cov + np.diag(2.0 * q**2 / period**2)
    return cov


def omega_var_from_std(omega_std: float, period: float) -> float:
    """sigma'^2 in (deg/s^2)^2 from the per-step standard deviation of omega's move in deg/s."""
    return (float(omega_std) / float(period)) ** 2


def arma_state_matrices(ar: Sequence[float], ma: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The observable canonical form of x_t = sum m_i x_t-i + eps_t + sum r_j eps_t-j.

    Returns
    -------
    F_a : ndarray, shape (r, r)
        r = max(p, q + 1); first column (m_1 .. m_r) zero-padded, ones on the superdiagonal.
    g_a : ndarray, shape (r,)
        How eps_t enters the state: (1, r_1 .. r_r-1), zero-padded. x_t is the first state.
    """
    m = np.atleast_1d(np.asarray(ar, dtype=float))
    r_ma = np.atleast_1d(np.asarray(ma, dtype=float))
    r = max(m.size, r_ma.size + 1, 1)
    f_a = np.eye(r, k=1)
    f_a[: m.size, 0] = m
    g_a = np.zeros(r)
    g_a[0] = 1.0
    g_a[1 : r_ma.size + 1] = r_ma
    return f_a, g_a


def conventional_model(
    rrw_cov: np.ndarray,
    arw_cov: np.ndarray,
    omega_var: float,
    period: float,
    *,
    p0: np.ndarray | None = None,
) -> LinearGaussianModel:
    """The conventional virtual gyroscope (the paper's Eq. 7-12), for n >= 2 gyros.

    Parameters
    ----------
    rrw_cov : ndarray, shape (n, n)
        Q', the covariance of the rate-random-walk driving noises, (deg/s^2)^2 (see
        :func:`rrw_covariance`).
    arw_cov : ndarray, shape (n, n)
        R, the per-sample measurement-noise covariance, (deg/s)^2 (see :func:`arw_covariance`).
    omega_var : float
        sigma'^2, the variance of omega's driving noise, (deg/s^2)^2: each step moves omega by
        T^2 omega_var in (deg/s)^2 (see :func:`omega_var_from_std`).
    period : float
        Sample period T in s.
    p0 : ndarray, shape (n + 1, n + 1), optional
        Covariance of the state before the first sample; default :func:`default_p0`.

    Returns
    -------
    LinearGaussianModel
        State [b_1 .. b_n, omega], x0 = 0.
    """
    from scipy.linalg import block_diag

    q_prime, r, t = _checked_inputs(rrw_cov, arw_cov, omega_var, period)
    n = r.shape[0]
    f = np.eye(n + 1)
    g = t * np.eye(n + 1)
    q = block_diag(q_prime, [[float(omega_var)]])
    h = np.hstack([np.eye(n), np.ones((n, 1))])
    return _model(f, g, q, h, r, p0 if p0 is not None else default_p0(r, None))


def arma_model(
    rrw_cov: np.ndarray,
    arw_cov: np.ndarray,
    omega_var: float,
    period: float,
    ar: Sequence[float],
    ma: Sequence[float],
    sigma2: float,
    *,
    p0: np.ndarray | None = None,
) -> LinearGaussianModel:
    """The ARMA-improved virtual gyroscope (the paper's Eq. 20-25), for n >= 2 gyros.

    Parameters
    ----------
    rrw_cov, arw_cov, omega_var, period
        As for :func:`conventional_model`.
    ar, ma : sequence of float
        (m_1 .. m_p) and (r_1 .. r_q) in the convention x_t = sum m_i x_t-i + eps_t + sum r_j eps_t-j.
    sigma2 : float
        Variance of eps_t in (deg/s)^2 (x_t is a rate residual; its Gamma entry is 1).
    p0 : ndarray, optional
        Covariance of the state before the first sample; default :func:`default_p0`.

    Returns
    -------
    LinearGaussianModel
        State [b_1 .. b_n, x_t, x_t-1 (.. the other ARMA states), omega], x0 = 0.
    """
    from scipy.linalg import block_diag

    q_prime, r, t = _checked_inputs(rrw_cov, arw_cov, omega_var, period)
    if not np.isfinite(sigma2) or sigma2 < 0:
        raise DataError(f"the ARMA residual variance must be >= 0, got {sigma2}")
    n = r.shape[0]
    f_a, g_a = arma_state_matrices(ar, ma)
    k = f_a.shape[0]
    f = block_diag(np.eye(n), f_a, [[1.0]])
    gamma_a = np.zeros((k, k))
    gamma_a[:, 0] = g_a
    g = block_diag(t * np.eye(n), gamma_a, [[t]])
    q = block_diag(q_prime, float(sigma2) * np.eye(k), [[float(omega_var)]])
    arma_row = np.zeros(k)
    arma_row[0] = 1.0
    h = np.hstack([np.eye(n), np.tile(arma_row, (n, 1)), np.ones((n, 1))])
    return _model(f, g, q, h, r, p0 if p0 is not None else default_p0(r, (f_a, g_a, float(sigma2))))


def default_p0(arw_cov: np.ndarray, arma: tuple[np.ndarray, np.ndarray, float] | None) -> np.ndarray:
    """The default covariance of the state before the first sample.

    Each b_i and omega start with the largest per-sample measurement variance (one sample tells no
    more), the ARMA states with their stationary covariance (sigma^2 I_r when the ARMA part is not
    stationary). Warm-up (see the pipeline) hides the start-up transient from the metrics.
    """
    from scipy.linalg import block_diag, solve_discrete_lyapunov

    n = arw_cov.shape[0]
    start = float(np.max(np.diag(arw_cov)))
    blocks = [start * np.eye(n)]
    if arma is not None:
        f_a, g_a, sigma2 = arma
        if np.all(np.abs(np.linalg.eigvals(f_a)) < 1.0):
            blocks.append(solve_discrete_lyapunov(f_a, sigma2 * np.outer(g_a, g_a)))
        else:
            blocks.append(sigma2 * np.eye(f_a.shape[0]))
    blocks.append(np.array([[start]]))
    return block_diag(*blocks)


def _model(
    f: np.ndarray, g: np.ndarray, q: np.ndarray, h: np.ndarray, r: np.ndarray, p0: np.ndarray
) -> LinearGaussianModel:
    return LinearGaussianModel(F=f, G=g, Q=q, H=h, R=r, x0=np.zeros(f.shape[0]), P0=p0)


def _checked_inputs(
    rrw_cov: np.ndarray, arw_cov: np.ndarray, omega_var: float, period: float
) -> tuple[np.ndarray, np.ndarray, float]:
    q_prime = _checked_cov(rrw_cov, "rrw_cov (Q')")
    r = _checked_cov(arw_cov, "arw_cov (R)")
    if q_prime.shape != r.shape:
        raise DataError(f"rrw_cov is {q_prime.shape} but arw_cov is {r.shape}: one row per gyro in both")
    if not np.isfinite(omega_var) or omega_var < 0:
        raise DataError(f"omega_var must be >= 0, got {omega_var}")
    if not np.isfinite(period) or period <= 0:
        raise DataError(f"the sample period must be > 0 s, got {period}")
    return q_prime, r, float(period)


def _checked_cov(matrix: np.ndarray, what: str) -> np.ndarray:
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] < 2:
        raise DataError(f"{what} must be an n x n matrix with n >= 2 gyros, got shape {m.shape}")
    if not np.all(np.isfinite(m)) or not np.allclose(m, m.T, rtol=1e-9, atol=0.0):
        raise DataError(f"{what} must be finite and symmetric")
    if np.min(np.linalg.eigvalsh(m)) < -1e-12 * max(1e-300, float(np.max(np.abs(m)))):
        raise DataError(f"{what} is not positive semi-definite (check the correlation matrix)")
    return m
