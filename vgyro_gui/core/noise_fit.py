"""IEEE Std 952 noise coefficients from an Allan deviation: the joint fit and the range fit.

Joint fit
    ``sigma^2(tau) = 3 Q^2/tau^2 + N^2/tau + (2 ln 2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2`` is linear in
    the squared coefficients, fitted by non-negative least squares (``scipy.optimize.nnls``). The
    estimates are weighted by their full covariance (generalised least squares): each variance is
    ``2 sigma_model^2 / edf`` (Greenhall's EDF, with the *model* value rather than the noisy estimate,
    which would favour the points that happen to fall low), and the correlation between taus comes
    from :mod:`vgyro_gui.core.allan_covariance`. The weights and the correlation are refreshed from the
    fitted model a few times (iteratively reweighted). The coefficients' covariance is the inverse of
    the GLS normal matrix over the active terms. A term whose squared coefficient is not at least one
    sigma above zero is *not identified*: its value is null, with a 2-sigma upper bound.

    Grid: use the octave grid. Denser grids (log, all) add points that are almost perfectly
    correlated with their neighbours, so they carry almost no new information; their covariance
    matrix is close to singular, and their cost grows with the number of points.

Range fit
    A line of fixed slope through the Allan deviation in log-log over a chosen tau range, read at the
    IEEE point of the term. The level is the mean of the points' levels ``ln adev + 1/(2 edf) - slope
    ln tau`` weighted by ``1/var(ln adev) = 2 edf``, so the line always lies within the points it
    was fitted to. (The GLS mean with the full covariance would be a little more efficient, but with
    points correlated at 0.9 it extrapolates: a K fit over three octaves of the sample recording
    landed at 276 when the points said 146 to 245.) The correlation of that pure noise type between
    the taus gives the level's variance, ``w^T C w``, which therefore does not shrink as points are
    added at ever closer taus, and the chi-square that tests the slope (GLS, ``n - 1`` dof).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from vgyro_gui.core.allan_covariance import correlation_for
from vgyro_gui.core.noise_terms import TERM_INFO, TERMS, Coefficient, NoiseTerms, term
from vgyro_gui.errors import DataError

#: reweighting passes of the joint fit (it converges in 2-3)
_PASSES = 5
#: a term stays in the model when dropping it raises the GLS chi-square by at least this
_DETECTION_CHI2 = 2.0
#: the upper bound of a term that is not identified, in sigmas of its squared coefficient
_BOUND_SIGMAS = 2.0
#: at most this many points enter a range fit (denser grids are thinned log-uniformly)
_MAX_RANGE_POINTS = 48


def _usable(allan) -> np.ndarray:
    """Indices of the points with a finite positive deviation and an EDF."""
    if allan.edf is None:
        raise ValueError("noise fits need the EDF: call allan_deviation(..., confidence=True)")
    ok = np.isfinite(allan.adev) & (allan.adev > 0) & np.isfinite(allan.edf) & (allan.edf > 0)
    return np.flatnonzero(ok)


def _rate_hz(allan) -> float:
    return float(allan.m[0] / allan.tau[0])


def _design(tau: np.ndarray) -> np.ndarray:
    """Allan variance basis of the five terms with unit coefficients, shape (len(tau), 5)."""
    return np.column_stack([TERM_INFO[name].avar_basis(tau) for name in TERMS])


def _nnls_scaled(a: np.ndarray, y: np.ndarray) -> np.ndarray:
    """NNLS with unit-norm columns (the basis spans many decades); zero columns give zero."""
    norms = np.linalg.norm(a, axis=0)
    keep = norms > 0
    x = np.zeros(a.shape[1])
    if keep.any():
        sol, _ = scipy.optimize.nnls(a[:, keep] / norms[keep], y, maxiter=50 * a.shape[1])
        x[keep] = sol / norms[keep]
    return x


def _scaled_inverse(f: np.ndarray) -> np.ndarray | None:
    """Inverse of a normal matrix after diagonal scaling; ``None`` when singular."""
    d = np.sqrt(np.diag(f))
    if not np.all(d > 0):
        return None
    g = f / np.outer(d, d)
    if np.linalg.cond(g) > 1e12:
        return None
    return np.linalg.inv(g) / np.outer(d, d)


@dataclass(frozen=True)
class JointFit:
    """Result of :func:`fit_joint`.

    Attributes
    ----------
    terms : the coefficients in customary units, with 1-sigma or upper bounds.
    coef2 : fitted squared coefficients in second units (:data:`TERMS` order; 0 where NNLS clipped).
    coef2_sigma : 1-sigma of ``coef2`` (NaN where the data give none).
    tau : taus [s] used by the fit; ``rate_hz`` the sampling rate [Hz].
    chi2, dof : GLS chi-square of the residuals and its degrees of freedom (points - active terms).
    """

    terms: NoiseTerms
    coef2: np.ndarray
    coef2_sigma: np.ndarray
    tau: np.ndarray
    rate_hz: float
    chi2: float
    dof: int

    def contributions(self, tau: np.ndarray) -> dict[str, np.ndarray]:
        """Allan deviation [deg/s] of each fitted term alone at ``tau`` [s]."""
        tau = np.asarray(tau, dtype=float)
        return {n: np.sqrt(self.coef2[i] * TERM_INFO[n].avar_basis(tau)) for i, n in enumerate(TERMS)}

    def model_adev(self, tau: np.ndarray) -> np.ndarray:
        """Allan deviation [deg/s] of the fitted model at ``tau`` [s]."""
        return np.sqrt(_design(np.atleast_1d(np.asarray(tau, dtype=float))) @ self.coef2)


def _coefficient(name: str, c: float, sigma_c: float, selected: bool) -> Coefficient:
    """A customary-unit coefficient from a squared coefficient ``c`` and its 1-sigma."""
    t = TERM_INFO[name]
    if not np.isfinite(sigma_c):
        return Coefficient(None, None, None, t.unit)
    if selected and c > 0:
        root = np.sqrt(c)
        return Coefficient(
            float(root * t.to_customary), float(sigma_c / (2 * root) * t.to_customary), None, t.unit
        )
    bound = np.sqrt(max(c, 0.0) + _BOUND_SIGMAS * sigma_c) * t.to_customary
    return Coefficient(None, None, float(bound), t.unit)


def _whitened(corr, a: np.ndarray, y: np.ndarray, edf: np.ndarray, coef2: np.ndarray):
    """``a`` and ``y`` whitened by the covariance of the estimates under the model ``coef2``."""
    mu = np.maximum(a @ coef2, 1e-3 * y)
    sd = mu * np.sqrt(2.0 / edf)
    cov = (np.eye(len(y)) if corr is None else corr.matrix(coef2)) * np.outer(sd, sd)
    chol = scipy.linalg.cholesky(cov + np.diag(1e-10 * sd**2), lower=True)
    return scipy.linalg.solve_triangular(chol, a, lower=True), scipy.linalg.solve_triangular(
        chol, y, lower=True
    )


def _fit_subset(aw: np.ndarray, yw: np.ndarray, active: list[int]) -> tuple[np.ndarray, float]:
    """NNLS over the ``active`` columns only; returns all five squared coefficients and the chi-square."""
    coef2 = np.zeros(aw.shape[1])
    if active:
        coef2[active] = _nnls_scaled(aw[:, active], yw)
    resid = yw - aw @ coef2
    return coef2, float(resid @ resid)


def fit_joint(allan, *, detection_chi2: float = _DETECTION_CHI2, correlated: bool = True) -> JointFit:
    """Fit the five-term Allan variance model to an Allan deviation of a rate in deg/s.

    Terms are selected by backward elimination: the term whose removal raises the GLS chi-square
    least is dropped while that rise is below 4 (a 2-sigma detection), then the weights are
    refreshed. This matters where two terms share the data, as K and R do on the last few octaves.

    Parameters
    ----------
    allan : an ``AllanResult`` with confidence intervals (``edf`` not ``None``), best on the octave grid.
    detection_chi2 : the chi-square rise that keeps a term in the model.
    correlated : use the correlation between taus (``False``: the naive weighted fit that treats the
        points as independent, kept to show how much it underestimates the uncertainties).

    Returns
    -------
    JointFit
        The coefficients; a term the data cannot resolve is not identified (value ``None``).
    """
    idx = _usable(allan)
    if idx.size == 0:
        raise DataError("no usable Allan deviation point to fit the noise terms")
    tau, m, edf = allan.tau[idx], allan.m[idx], allan.edf[idx]
    y = allan.adev[idx] ** 2
    a = _design(tau)
    rate_hz = _rate_hz(allan)
    corr = correlation_for(m, rate_hz) if correlated else None
    coef2 = _nnls_scaled(a / (y * np.sqrt(2 / edf))[:, None], 1 / np.sqrt(2 / edf))
    active = [k for k in range(len(TERMS)) if coef2[k] > 0]
    while True:
        for _ in range(_PASSES):
            aw, yw = _whitened(corr, a, y, edf, coef2)
            coef2, chi2 = _fit_subset(aw, yw, active)
            active = [k for k in active if coef2[k] > 0]
        rises = {k: _fit_subset(aw, yw, [j for j in active if j != k])[1] - chi2 for k in active}
        weakest = min(rises, key=rises.get, default=None)
        if weakest is None or rises[weakest] >= detection_chi2:
            break
        active.remove(weakest)
        coef2[weakest] = 0.0
    normal = aw.T @ aw
    sigma = np.full(len(TERMS), np.nan)
    inv = _scaled_inverse(normal[np.ix_(active, active)]) if active else None
    if inv is not None:
        sigma[active] = np.sqrt(np.diag(inv))
    free = coef2.copy()
    for k in sorted(set(range(len(TERMS))) - set(active)):
        # a term left out: its unconstrained estimate and sigma when freed alongside the selected ones
        sub = [*active, k]
        inv_k = _scaled_inverse(normal[np.ix_(sub, sub)])
        if inv_k is not None:
            sigma[k] = np.sqrt(inv_k[-1, -1])
            free[k] = (inv_k @ (aw[:, sub].T @ yw))[-1]
    terms = NoiseTerms(**{n: _coefficient(n, free[i], sigma[i], i in active) for i, n in enumerate(TERMS)})
    return JointFit(terms, coef2, sigma, tau, rate_hz, chi2, int(idx.size - len(active)))


@dataclass(frozen=True)
class RangeFit:
    """Result of :func:`fit_range`: a fixed-slope line through the Allan deviation.

    Attributes
    ----------
    term : the term's name; ``tau_min``, ``tau_max`` : the range asked [s].
    coefficient : the term's coefficient (customary units) with its 1-sigma.
    level : the line is ``adev = level * tau^slope`` (adev in deg/s, tau in s).
    n_points : points used; ``chi2`` : GLS chi-square of the log residuals about the best level
        (about ``n_points - 1`` when the slope fits the data).
    line_tau, line_adev : two points [s], [deg/s] that draw the line over the range.
    """

    term: str
    tau_min: float
    tau_max: float
    coefficient: Coefficient
    level: float
    n_points: int
    chi2: float
    line_tau: np.ndarray
    line_adev: np.ndarray

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {
            "term": self.term,
            "tau_min_s": self.tau_min,
            "tau_max_s": self.tau_max,
            "n_points": self.n_points,
            "chi2": self.chi2,
            "coefficient": self.coefficient.to_dict(),
        }


def _thin(idx: np.ndarray, limit: int) -> np.ndarray:
    """At most ``limit`` of the indices, evenly spread in position (log-spaced taus stay log-spaced)."""
    if idx.size <= limit:
        return idx
    return idx[np.unique(np.round(np.linspace(0, idx.size - 1, limit)).astype(int))]


def fit_range(allan, term_name: str, tau_min: float, tau_max: float, *, correlated: bool = True) -> RangeFit:
    """Fit the line of ``term_name``'s slope to the points with ``tau_min <= tau <= tau_max``.

    Parameters
    ----------
    allan : an ``AllanResult`` of a rate in deg/s, with confidence intervals.
    term_name : one of :data:`TERMS`.
    tau_min, tau_max : the range [s], inclusive.
    correlated : use the correlation between taus (``False``: the naive weighted mean).

    Raises
    ------
    DataError
        When no usable point lies in the range.
    """
    t = term(term_name)
    lo_tau, hi_tau = sorted((float(tau_min), float(tau_max)))
    usable = _usable(allan)
    inside = (allan.tau[usable] >= lo_tau * (1 - 1e-9)) & (allan.tau[usable] <= hi_tau * (1 + 1e-9))
    sel = _thin(np.flatnonzero(inside), _MAX_RANGE_POINTS)
    idx = usable[sel]
    if idx.size == 0:
        raise DataError(f"no Allan deviation point between tau = {lo_tau:g} s and {hi_tau:g} s")
    tau, edf = allan.tau[idx], allan.edf[idx]
    # ln of a chi-square estimate is biased low by about 1/edf (variance), 1/(2 edf) (deviation)
    y = np.log(allan.adev[idx]) + 1.0 / (2.0 * edf) - t.slope * np.log(tau)
    sd = np.sqrt(1.0 / (2.0 * edf))
    rate_hz = _rate_hz(allan)
    if correlated:  # computed on all usable points (shared with the joint fit and other ranges)
        corr = correlation_for(allan.m[usable], rate_hz).pure_term(term_name)[np.ix_(sel, sel)]
    else:
        corr = np.eye(idx.size)
    cov = corr * np.outer(sd, sd) + np.diag(1e-10 * sd**2)
    # the level: the EDF-weighted mean of the points' own levels, so the line lies among the points
    # (a GLS mean of strongly correlated points can land outside them); its variance: w^T C w
    w = 1.0 / sd**2
    w /= w.sum()
    ln_level = float(w @ y)
    var = float(w @ cov @ w)
    # goodness of fit of the slope: the GLS chi-square (minimised over the level, n - 1 dof)
    ones = np.ones(idx.size)
    gls = np.linalg.solve(cov, ones)
    resid = y - float(gls @ y) / float(gls.sum())
    chi2 = float(resid @ np.linalg.solve(cov, resid))
    level = float(np.exp(ln_level))
    value = t.coefficient_from_line(level)
    coefficient = Coefficient(value, value * np.sqrt(var), None, t.unit)
    line_tau = np.array([tau[0], tau[-1]])
    return RangeFit(
        term_name,
        lo_tau,
        hi_tau,
        coefficient,
        level,
        int(idx.size),
        chi2,
        line_tau,
        level * line_tau**t.slope,
    )
