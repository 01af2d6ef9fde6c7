"""The exact Gaussian likelihood of an ARMA(p, q) model, and its maximum: the ARMA fit's maximum likelihood
(:func:`~vgyro_gui.core.fusion.arma.fit_mle`).

Why not statsmodels' ARIMA, which did this before and stays the reference (tests/core/test_arma.py,
tests/benchmarks/bench_arma.py): its Kalman filter, in Cython, holds the GIL through each of the fit's
30-300 likelihood passes, so the fusion's comparison job, in a thread beside the filters
(:mod:`~vgyro_gui.core.fusion.beside`), stood still for the whole fit: on 8 h x 3 at 100 Hz the fit's
fallback took 0.85-0.96 s with one core busy, in the middle of the fusion's critical path. Here the
filter is a numba kernel that runs without the GIL
(:func:`~vgyro_gui.core.kalman.kernels.arma_innovations`).

The model (the sign convention of :mod:`~vgyro_gui.core.fusion.arma`), on the demeaned series:

- state space in Harvey's form: r = max(p, q + 1) states, transition ``T`` with the AR coefficients in its
  first column and ones above the diagonal, ``x_t = state[0]``, the innovation loaded by ``R = (1, r1,
  ..., rq)`` (zero-padded to r);
- the state starts from its stationary distribution (mean 0, covariance ``P0 = T P0 T' + R R'``): the
  exact likelihood, as statsmodels' for a stationary model; a missing sample (NaN) is predicted over;
- sigma2 is concentrated out: the filter run with a unit innovation variance gives each innovation v_t
  and its variance F_t, ``sigma2 = sum(v_t^2 / F_t) / n`` and ``log L = -n/2 (log(2 pi sigma2) + 1) -
  1/2 sum(log F_t)`` over the n samples measured;
- stationary and invertible by construction: the optimizer moves unconstrained values u, mapped to
  partial autocorrelations ``u / sqrt(1 + u^2)`` in (-1, 1), and from them to the coefficients by the
  Durbin-Levinson recursion (Barndorff-Nielsen and Schou 1973, Monahan 1984): every such polynomial has
  its roots outside the unit circle, and every polynomial that has is reached. The MA polynomial ``1 + r1
  L + ...`` takes the same map with the signs turned;
- the optimizer: scipy's L-BFGS-B on ``-log L / n`` (finite-difference gradient), at most
  ``max_iterations`` iterations, from the start given (:func:`~vgyro_gui.core.fusion.arma.fit_mle`: the
  least-squares fit, its inadmissible roots reflected).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from vgyro_gui.core.kalman.kernels import arma_innovations

#: a partial autocorrelation of a start value is kept this far inside (-1, 1) (a root on the unit
#: circle would map to an infinite unconstrained value)
PACF_MARGIN = 1e-12
#: L-BFGS-B stops when -log L / n changes by less than this, relative (its default, 2.2e-9, stopped 4e-6
#: log-likelihood units short of statsmodels' optimum on 16,384 samples; this, within 2e-7) ...
OBJECTIVE_RTOL = 1e-13
#: ... or when every component of its (finite-difference) gradient is below this
GRADIENT_TOL = 1e-9
#: the objective of a model whose filter fails (a variance not positive): worse than any real one
FAILED_OBJECTIVE = 1e10


class ExactFit(NamedTuple):
    """The maximum: ``ar`` (m1..mp), ``ma`` (r1..rq), ``sigma2`` (the series' units squared), ``loglik``
    (the exact log-likelihood of the series as given), and the likelihood ``evaluations`` made."""

    ar: np.ndarray
    ma: np.ndarray
    sigma2: float
    loglik: float
    evaluations: int


def coefficients(u: np.ndarray) -> np.ndarray:
    """The AR coefficients (m1..mk) of ``x_t = m1 x_{t-1} + ...`` whose partial autocorrelations are ``u /
    sqrt(1 + u^2)``: a stationary polynomial for any real ``u`` (k,)."""
    pacf = np.asarray(u, dtype=float) / np.sqrt(1.0 + np.square(u))
    phi = np.empty(0)
    for r in pacf:
        phi = np.r_[phi - r * phi[::-1], r]
    return phi


def unconstrained(phi: np.ndarray) -> np.ndarray:
    """The inverse of :func:`coefficients` for a stationary ``phi`` (the Durbin-Levinson step-down), its
    partial autocorrelations held :data:`PACF_MARGIN` inside (-1, 1)."""
    phi = np.asarray(phi, dtype=float)
    pacf = np.empty(phi.size)
    for k in range(phi.size - 1, -1, -1):
        r = float(np.clip(phi[k], -1.0 + PACF_MARGIN, 1.0 - PACF_MARGIN))
        pacf[k] = r
        phi = (phi[:k] + r * phi[:k][::-1]) / (1.0 - r * r)
    return pacf / np.sqrt(1.0 - np.square(pacf))


def log_likelihood(ar: np.ndarray, ma: np.ndarray, series: np.ndarray) -> tuple[float, float]:
    """``(log L, sigma2)`` of the stationary, invertible ARMA model (``ar``, ``ma``) for the demeaned
    ``series`` (NaN: missing), sigma2 concentrated out (see the module docstring); ``(-inf, nan)`` when
    its filter fails."""
    p, q = len(ar), len(ma)
    r = max(p, q + 1)
    phi, loading = np.zeros(r), np.zeros(r)
    phi[:p], loading[0], loading[1 : q + 1] = ar, 1.0, ma
    transition = np.eye(r, k=1)
    transition[:, 0] = phi
    noise = np.outer(loading, loading)
    try:  # vec(P0) = (I - T (x) T)^-1 vec(R R')
        start = np.linalg.solve(np.eye(r * r) - np.kron(transition, transition), noise.ravel()).reshape(r, r)
    except np.linalg.LinAlgError:
        return -math.inf, math.nan
    squares, logs, measured = arma_innovations(phi, loading, (start + start.T) / 2, series)
    if not (measured and squares > 0 and math.isfinite(squares + logs)):
        return -math.inf, math.nan
    sigma2 = squares / measured
    return -0.5 * measured * (math.log(2 * math.pi * sigma2) + 1.0) - 0.5 * logs, sigma2


def maximum_likelihood(
    series: np.ndarray,
    start_ar: np.ndarray,
    start_ma: np.ndarray,
    max_iterations: int,
    on_evaluation: Callable[[], None] | None = None,
) -> ExactFit:
    """The ARMA(len(start_ar), len(start_ma)) model of most likelihood for the demeaned ``series`` (NaN:
    missing), from the stationary, invertible start (``start_ar``, ``start_ma``); ``on_evaluation`` is
    called before each likelihood evaluation (it may raise to stop the fit)."""
    from scipy.optimize import minimize

    p = len(start_ar)
    measured = max(1, int(np.count_nonzero(np.isfinite(series))))
    evaluations = [0]

    def model(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return coefficients(u[:p]), -coefficients(u[p:])

    def objective(u: np.ndarray) -> float:
        if on_evaluation is not None:
            on_evaluation()
        evaluations[0] += 1
        loglik, _ = log_likelihood(*model(u), series)
        return -loglik / measured if math.isfinite(loglik) else FAILED_OBJECTIVE

    u0 = np.r_[unconstrained(start_ar), unconstrained(-np.asarray(start_ma, dtype=float))]
    found = minimize(
        objective,
        u0,
        method="L-BFGS-B",
        options={"maxiter": max_iterations, "ftol": OBJECTIVE_RTOL, "gtol": GRADIENT_TOL},
    )
    ar, ma = model(found.x)
    loglik, sigma2 = log_likelihood(ar, ma, series)
    return ExactFit(ar, ma, sigma2, loglik, evaluations[0])
