"""Correlation between gyros' drift and the noise covariance matrices of the Kalman filters.

The paper (Section 3, Table 2) correlates the gyros' *random drift*: the rate after a third-order
polynomial detrend. The Kalman filters need covariance matrices built from per-gyro coefficients
and that correlation, ``C_ij = rho_ij c_i c_j`` (the paper's Eq. 12 prints ``rho_ij sigma_i^2
sigma_j^2``, which is not a covariance; its units only work as ``rho_ij sigma_i sigma_j``).

Per-sample conversion of the IEEE coefficients (sample period ``T = 1 / rate_hz`` in s):

- angle random walk N [deg/h^0.5]: white rate noise of variance ``(N / 60)^2 / T`` [(deg/s)^2];
- rate random walk K [deg/h^1.5]: the bias steps by a white increment of variance
  ``(K / 3600^1.5)^2 T`` [(deg/s)^2] each sample (``K^2 tau / 3`` is its Allan variance).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.preprocess import detrend, detrended_blocks
from vgyro_gui.errors import DataError

#: records up to this size [bytes] are detrended whole (their correlation to the last bit as always);
#: larger ones (an overnight record: 1 GB) block by block, with no copy: the sums differ by rounding
#: (2e-14 relative measured), which a fusion of gyros correlated at 0.996 amplifies to 4e-6 of VG1's std
WHOLE_BYTES = 1 << 26

#: the paper's detrend order for the drift correlation
PAPER_DETREND_ORDER = 3


def correlation_matrix(data: np.ndarray, detrend_order: int | None = PAPER_DETREND_ORDER) -> np.ndarray:
    """Pearson correlation between the gyros' detrended drift (the paper's Table 2).

    Parameters
    ----------
    data : array (N, n)
        Rates of ``n`` gyros sampled together (any common unit); rows with NaN (a gyro's missing or
        despiked sample) are left out: the correlation uses the samples every gyro has.
    detrend_order : int or None
        Polynomial order removed from each gyro first (0..5; 3 as in the paper); ``None`` for none.

    Returns
    -------
    ndarray (n, n)
        Symmetric, unit diagonal. A gyro whose drift is constant has correlation 0 with the others.
    """
    x = np.asarray(data, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim == 2 and np.isnan(x).any():
        x = x[~np.isnan(x).any(axis=1)]
    if x.ndim != 2 or x.shape[0] < 2:
        raise DataError(f"correlation needs at least 2 samples of each gyro, got shape {x.shape}")
    if x.nbytes <= WHOLE_BYTES:
        x = detrend(x, detrend_order) if detrend_order is not None else x - x.mean(axis=0)
        products, squares = x.T @ x, np.einsum("ij,ij->j", x, x)
    else:
        products = np.zeros((x.shape[1], x.shape[1]))
        squares = np.zeros(x.shape[1])
        for block in detrended_blocks(x, detrend_order):  # summed block by block: no copy of the record
            products += block.T @ block
            squares += np.einsum("ij,ij->j", block, block)
    return correlation_from_sums(products, squares)


def correlation_from_sums(products: np.ndarray, squares: np.ndarray) -> np.ndarray:
    """The correlation (n, n) of centred data from their sums ``X^T X`` (n, n) and ``sum X^2`` (n,)
    (:func:`correlation_matrix`'s last step; a constant gyro, ``squares`` 0, gets 0 with the others)."""
    scale = np.sqrt(squares)
    safe = np.where(scale > 0, scale, 1.0)
    corr = products / np.outer(safe, safe)
    corr[scale == 0, :] = 0.0
    corr[:, scale == 0] = 0.0
    np.fill_diagonal(corr, 1.0)
    return np.clip(corr, -1.0, 1.0)


def covariance_from_correlation(scales: np.ndarray, correlation: np.ndarray) -> np.ndarray:
    """``C_ij = rho_ij c_i c_j`` from per-gyro standard deviations ``c`` and a correlation matrix.

    Parameters
    ----------
    scales : array (n,)
        Standard deviations (>= 0), any unit; the result is in that unit squared.
    correlation : array (n, n)
        Symmetric with unit diagonal and entries in [-1, 1].
    """
    c = np.asarray(scales, dtype=float)
    rho = np.asarray(correlation, dtype=float)
    if c.ndim != 1 or rho.shape != (c.size, c.size):
        raise DataError(
            f"covariance: {c.size} scales need a {c.size} x {c.size} correlation, got {rho.shape}"
        )
    if np.any(c < 0) or not np.allclose(rho, rho.T) or np.any(np.abs(rho) > 1 + 1e-12):
        raise DataError("covariance: scales must be >= 0 and the correlation symmetric within [-1, 1]")
    return rho * np.outer(c, c)


def arw_covariance_per_sample(
    n_deg_per_sqrt_h: ArrayLike, rate_hz: float, correlation: np.ndarray
) -> np.ndarray:
    """Per-sample covariance [(deg/s)^2] of the gyros' white rate noise from their N [deg/h^0.5]."""
    sd = (
        np.asarray(n_deg_per_sqrt_h, dtype=float)
        / TERM_INFO["angle_random_walk"].to_customary
        * np.sqrt(rate_hz)
    )
    return covariance_from_correlation(sd, correlation)


def rrw_covariance_per_step(k_deg_per_h15: ArrayLike, rate_hz: float, correlation: np.ndarray) -> np.ndarray:
    """Per-sample covariance [(deg/s)^2] of the bias random-walk increments from K [deg/h^1.5]."""
    sd = (
        np.asarray(k_deg_per_h15, dtype=float) / TERM_INFO["rate_random_walk"].to_customary / np.sqrt(rate_hz)
    )
    return covariance_from_correlation(sd, correlation)
