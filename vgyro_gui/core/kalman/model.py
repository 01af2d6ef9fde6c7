"""The linear Gaussian state-space model the Kalman filter runs (its step convention and the
filters: :mod:`vgyro_gui.core.kalman.filter`, which re-exports it)::

    x_k = F x_{k-1} + G w_{k-1},   w ~ N(0, Q)      (state noise covariance G Q G^T, the paper's Gamma W)
    z_k = H x_k + v_k,             v ~ N(0, R)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LinearGaussianModel"]


def _frozen(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite values")
    array.setflags(write=False)
    return array


def _check_symmetric(name: str, M: np.ndarray) -> None:
    if not np.allclose(M, M.T, rtol=1e-10, atol=0.0):
        raise ValueError(f"{name} must be symmetric")


@dataclass(frozen=True, eq=False)
class LinearGaussianModel:
    """A time-invariant linear Gaussian state-space model.

    Parameters
    ----------
    F : (n, n) array_like
        State transition (the paper's Phi).
    G : (n, r) array_like
        Noise input matrix (the paper's Gamma).
    Q : (r, r) array_like
        Covariance of the driving noise w (symmetric positive semi-definite).
    H : (m, n) array_like
        Measurement matrix.
    R : (m, m) array_like
        Measurement noise covariance, symmetric positive definite (units of the measurements squared,
        e.g. (deg/s)^2).
    x0 : (n,) array_like
        State before the first sample.
    P0 : (n, n) array_like
        Covariance of ``x0`` (symmetric positive semi-definite).

    Raises
    ------
    ValueError
        When a matrix has the wrong shape, is not finite, or is not symmetric (R: not positive definite).
    """

    F: np.ndarray
    G: np.ndarray
    Q: np.ndarray
    H: np.ndarray
    R: np.ndarray
    x0: np.ndarray
    P0: np.ndarray
    state_noise: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        F = np.asarray(self.F, dtype=float)
        if F.ndim != 2 or F.shape[0] != F.shape[1]:
            raise ValueError(f"F must be a square matrix, got shape {F.shape}")
        n = F.shape[0]
        G = np.asarray(self.G, dtype=float)
        if G.ndim != 2 or G.shape[0] != n:
            raise ValueError(f"G must have shape ({n}, r), got {G.shape}")
        H = np.asarray(self.H, dtype=float)
        if H.ndim != 2 or H.shape[1] != n:
            raise ValueError(f"H must have shape (m, {n}), got {H.shape}")
        m, r = H.shape[0], G.shape[1]
        values = {
            "F": _frozen("F", F, (n, n)),
            "G": _frozen("G", G, (n, r)),
            "Q": _frozen("Q", self.Q, (r, r)),
            "H": _frozen("H", H, (m, n)),
            "R": _frozen("R", self.R, (m, m)),
            "x0": _frozen("x0", self.x0, (n,)),
            "P0": _frozen("P0", self.P0, (n, n)),
        }
        for name in ("Q", "R", "P0"):
            _check_symmetric(name, values[name])
        try:
            np.linalg.cholesky(values["R"])
        except np.linalg.LinAlgError:
            raise ValueError("R must be positive definite") from None
        for name, value in values.items():
            object.__setattr__(self, name, value)
        W = values["G"] @ values["Q"] @ values["G"].T
        W = 0.5 * (W + W.T)
        W.setflags(write=False)
        object.__setattr__(self, "state_noise", W)

    @property
    def n_states(self) -> int:
        """Number of states n."""
        return self.F.shape[0]

    @property
    def n_obs(self) -> int:
        """Number of measurements per sample m."""
        return self.H.shape[0]
