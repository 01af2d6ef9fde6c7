"""The full-noise-model virtual gyroscope: the reference design the paper's ARMA state approximates.

State ``[b_1 .. b_n, g_1 .. g_n, omega]``: each gyro's rate random walk b_i (K, as in the conventional
model), its bias instability as a first-order Gauss-Markov state g_i, and the common rate omega (a random
walk, step sigma'). Measurements ``z_i = b_i + g_i + omega + v_i`` with v ~ N(0, R) (N, quantization and
the correlation, as in the conventional model)::

    F = blkdiag(I_n, diag(phi_i), 1),  phi_i = exp(-T / Tc_i)
    G = blkdiag(T I_n, I_n, T),         Q = blkdiag(Q', Q_g, sigma'^2)
    Q_g,ij = rho_ij s_i s_j sqrt((1 - phi_i^2)(1 - phi_j^2))       (g_i has stationary variance s_i^2)
    H = [I_n | I_n | 1]

**Fitting the Gauss-Markov states to B** (:func:`gauss_markov_fit`). A first-order Gauss-Markov process of
stationary standard deviation s and correlation time Tc has the Allan variance

    sigma^2(tau) = 2 s^2 (Tc / tau) [1 - (Tc / (2 tau)) (3 - 4 e^(-tau/Tc) + e^(-2 tau/Tc))],

a hump whose peak lies at tau = :data:`GM_PEAK_X` Tc with the value :data:`GM_PEAK_ADEV` s. Bias
instability B (IEEE Std 952) is the flicker floor, where the Allan deviation is flat at
sqrt(2 ln 2 / pi) B = 0.664 B. The fit puts the hump's peak on that floor: its level (s = 0.664 B /
0.6174) and its position (Tc = tau_floor / 1.893, tau_floor = where the gyro's Allan deviation is lowest,
i.e. where the flicker floor lies). A gyro whose B is not identified has no Gauss-Markov state (s = 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.kalman.filter import LinearGaussianModel
from vgyro_gui.core.noise.terms import FLICKER_FACTOR, TERM_INFO

#: tau / Tc at the peak of a first-order Gauss-Markov process's Allan deviation
GM_PEAK_X = 1.892617680884225
#: the peak Allan deviation over the process's stationary standard deviation
GM_PEAK_ADEV = 0.6173642831444407


@dataclass(frozen=True)
class GaussMarkovState:
    """One gyro's bias-instability state: stationary std ``sigma`` (deg/s) and correlation time ``tc_s``
    (s), fitted to ``b_deg_h`` (B in deg/h, ``None`` if not identified) at ``tau_floor_s``."""

    name: str
    sigma: float
    tc_s: float
    b_deg_h: float | None
    tau_floor_s: float

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (units in the keys)."""
        return {
            "name": self.name,
            "sigma_deg_s": self.sigma,
            "tc_s": self.tc_s,
            "B_deg_h": self.b_deg_h,
            "tau_floor_s": self.tau_floor_s,
        }


def gm_adev(tau: np.ndarray, sigma: float, tc_s: float) -> np.ndarray:
    """Allan deviation (deg/s) of a first-order Gauss-Markov rate of std ``sigma`` and time ``tc_s``."""
    x = np.asarray(tau, dtype=float) / tc_s
    avar = 2 * sigma**2 / x * (1 - (3 - 4 * np.exp(-x) + np.exp(-2 * x)) / (2 * x))
    return np.sqrt(avar)


def gauss_markov_fit(name: str, b_deg_h: float | None, tau_floor_s: float) -> GaussMarkovState:
    """The Gauss-Markov state whose Allan-deviation peak is the flicker floor 0.664 B at ``tau_floor_s``."""
    tc = float(tau_floor_s) / GM_PEAK_X
    if b_deg_h is None or not math.isfinite(b_deg_h) or b_deg_h <= 0:
        return GaussMarkovState(name, 0.0, tc, None, float(tau_floor_s))
    b_deg_s = float(b_deg_h) / TERM_INFO["bias_instability"].to_customary
    sigma = FLICKER_FACTOR * b_deg_s / GM_PEAK_ADEV
    return GaussMarkovState(name, sigma, tc, float(b_deg_h), float(tau_floor_s))


def full_model(
    rrw_cov: np.ndarray,
    arw_cov: np.ndarray,
    omega_var: float,
    period: float,
    states: Sequence[GaussMarkovState],
    correlation: np.ndarray,
) -> LinearGaussianModel:
    """The full-noise-model virtual gyroscope (see the module docstring).

    Parameters
    ----------
    rrw_cov, arw_cov, omega_var, period
        As for :func:`~vgyro_gui.core.fusion.models.conventional_model`.
    states : sequence of GaussMarkovState
        One per gyro (:func:`gauss_markov_fit`).
    correlation : (n, n) ndarray
        rho between the gyros, for the Gauss-Markov driving noises too.
    """
    from scipy.linalg import block_diag

    n = arw_cov.shape[0]
    t = float(period)
    phi = np.array([math.exp(-t / s.tc_s) for s in states])
    s = np.array([s.sigma for s in states])
    drive = s * np.sqrt(1 - phi**2)
    q_g = np.asarray(correlation, dtype=float) * np.outer(drive, drive)
    f = block_diag(np.eye(n), np.diag(phi), [[1.0]])
    g = block_diag(t * np.eye(n), np.eye(n), [[t]])
    q = block_diag(rrw_cov, q_g, [[float(omega_var)]])
    h = np.hstack([np.eye(n), np.eye(n), np.ones((n, 1))])
    start = float(np.max(np.diag(arw_cov)))
    p0 = block_diag(start * np.eye(n), np.asarray(correlation) * np.outer(s, s), [[start]])
    return LinearGaussianModel(F=f, G=g, Q=_sym(q), H=h, R=arw_cov, x0=np.zeros(2 * n + 1), P0=_sym(p0))


def _sym(m: np.ndarray) -> np.ndarray:
    return 0.5 * (m + m.T)
