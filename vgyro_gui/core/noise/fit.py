"""IEEE Std 952 noise coefficients from an Allan deviation: the joint fit and the range fit.

Joint fit
    ``sigma^2(tau) = 3 Q^2/tau^2 + N^2/tau + (2 ln 2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2`` with
    non-negative squared coefficients, fitted in log space. An overlapping Allan variance estimate is
    about ``sigma^2 chi^2_edf / edf``, so its log has a variance ``psi'(edf/2)`` (about ``2/edf``) that
    does not depend on the model's level, and a bias ``psi(edf/2) - ln(edf/2)`` (about ``-1/edf``)
    that is removed. The EDF is Greenhall's for the *model's* noise mix (each term's EDF weighted by
    its share of the variance), not for the noise type identified point by point, which is noisy at
    long tau: a white-noise point at 164 s read as flicker PM got an EDF of 932 instead of 64, and
    the fit then "found" bias instability. The correlation between the log estimates at different
    taus is that of the estimates, from :mod:`vgyro_gui.core.allan.covariance`. The fit minimises the
    generalised chi-square of the log residuals (Gauss-Newton, each step a non-negative least
    squares), which is ``-2 ln L`` of that Gaussian model up to a constant.

    The covariance (EDF and correlation) is refreshed from the fit of all five terms until it
    settles, then every subset of the terms is fitted with that *same* covariance, so chi-square
    differences are likelihood ratios. The model chosen minimises ``chi2 + 4 * terms`` (a term must
    gain 4, a one-sided 2-sigma detection for a coefficient bounded at 0). Rate ramp enters only
    alongside rate random walk: on the last octaves the two are nearly collinear, and a rising tail
    that either explains is rate random walk unless the ramp adds to it. The coefficients'
    covariance is the inverse of the Gauss-Newton normal matrix of the chosen terms. A term left out
    is *not identified*: its value is null and its upper bound is the profile bound, the value at
    which the best fit with the term held there has a chi-square 4 above the minimum with the term
    free (it accounts for the terms it trades off against, as rate random walk does with bias
    instability and rate ramp).

    Goodness of fit and its consequences (see :mod:`vgyro_gui.core.noise.quality`): the chi-square's
    p-value; below ``P_REJECT`` = 0.001 the fit is rejected, the selection is redone with the
    detection and bound thresholds scaled by ``chi2 / dof`` of the chosen model (quasi-likelihood),
    the sigmas are scaled by its square root, and an identified term whose own contribution rises
    above the curve's 99.9 % band where it dominates is left out (its bound is then the band's
    limit). By default the short taus bent by the sensor's output filter are left out first
    (``quality.bandwidth_cut``); a ``tau_range`` set by hand replaces that. The fitted model's
    residuals are kept in sigmas (``residual_z``) with ``in_band``: which points lie within the band.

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

import itertools
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.special

from vgyro_gui.core.allan.confidence import greenhall_edf
from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.noise.quality import (
    P_REJECT,
    Z_BAND,
    BandwidthCut,
    bandwidth_cut,
    dispersion,
    longest_run,
    p_value,
)
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms, term
from vgyro_gui.errors import DataError

#: at most this many refreshes of the covariance from the full model (it settles in 2-3)
_PASSES = 5
#: the chi-square (-2 ln L) a term must gain to enter the model
_DETECTION_CHI2 = 4.0
#: a not-identified term's upper bound: where the profile chi-square is this much above its minimum
_BOUND_CHI2 = 4.0
#: Gauss-Newton steps per fit, and the relative chi-square change that ends them
_GN_STEPS = 40
_GN_TOL = 1e-10
_RRW, _RAMP = TERMS.index("rate_random_walk"), TERMS.index("rate_ramp")
_Q, _N = TERMS.index("quantization"), TERMS.index("angle_random_walk")
#: the sensor's output filter: white noise through a filter of time constant Tc has, well past Tc,
#: the Allan variance N^2/tau - F/tau^2 with F = 3 N^2 Tc / 2 (IEEE's Markov term expanded); the
#: sixth column of the fit, after the five TERMS, entering only with N and never with Q (the same
#: tau^-2 with the other sign: only their difference shows)
_FILTER = len(TERMS)
_COLUMNS = len(TERMS) + 1
#: the key and unit of the filter's time constant among the coefficients
FILTER_KEY, FILTER_UNIT = "output_filter_time_constant", "s"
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
    """Allan variance basis of the five terms and the filter's tail with unit coefficients, shape
    (len(tau), 6)."""
    return np.column_stack([*(TERM_INFO[name].avar_basis(tau) for name in TERMS), -(np.asarray(tau) ** -2.0)])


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
    coef2 : fitted squared coefficients in second units (:data:`TERMS` order; 0 for a term left out).
    coef2_sigma : 1-sigma of ``coef2``; for a term left out, its sigma were it freed alongside the
        chosen ones (NaN where the data give none).
    tau : taus [s] used by the fit; ``rate_hz`` the sampling rate [Hz].
    chi2, dof : generalised chi-square of the log residuals and its degrees of freedom (points -
        chosen terms).
    p_value : upper-tail probability of ``chi2``; ``rejected`` when below ``quality.P_REJECT``.
    scale : factor the sigmas were multiplied by (``sqrt(chi2 / dof)`` when rejected, else 1).
    residual_z : log residual of each point at ``tau`` against the model, in its sigmas.
    log_sigma : sigma of the log Allan variance of each point (under the model's noise mix).
    in_band : whether each point lies within the curve's 99.9 % band of the model.
    cut : the short taus left out for the sensor's bandwidth (None: nothing cut).
    tau_range : the range set by hand [s] (None: automatic).
    dropped : terms left out because their contribution rose above the curve.
    output_filter : the sensor's output-filter time constant [s] (``-3 N^2 Tc / (2 tau^2)`` in the
        Allan variance), value and sigma when identified, else its upper bound.
    """

    terms: NoiseTerms
    coef2: np.ndarray
    coef2_sigma: np.ndarray
    tau: np.ndarray
    rate_hz: float
    chi2: float
    dof: int
    p_value: float = float("nan")
    scale: float = 1.0
    residual_z: np.ndarray | None = None
    in_band: np.ndarray | None = None
    cut: BandwidthCut | None = None
    tau_range: tuple[float, float] | None = None
    dropped: tuple[str, ...] = ()
    output_filter: Coefficient = Coefficient(None, None, None, FILTER_UNIT)
    log_sigma: np.ndarray | None = None

    def curve_band(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` Allan deviation [deg/s] of the measured curve's 99.9 % band at :attr:`tau`
        (the bias-corrected points, each with the sigma of its log under the model's noise mix)."""
        ln_var = np.log(self.model_adev(self.tau) ** 2) + self.residual_z * self.log_sigma
        return np.exp((ln_var - Z_BAND * self.log_sigma) / 2), np.exp((ln_var + Z_BAND * self.log_sigma) / 2)

    @property
    def rejected(self) -> bool:
        """Whether the model is rejected (p-value below ``quality.P_REJECT``)."""
        return bool(np.isfinite(self.p_value) and self.p_value < P_REJECT)

    @property
    def claimed_tau(self) -> tuple[float, float]:
        """The tau range [s] over which the model stays within the curve's band: the longest run of
        fitted points inside it (the whole fitted range for a model that describes the data)."""
        if self.in_band is None:
            return float(self.tau[0]), float(self.tau[-1])
        run = longest_run(self.in_band)
        if run is None:
            return float("nan"), float("nan")
        return float(self.tau[run[0]]), float(self.tau[run[1]])

    def quality_note(self, name: str) -> str | None:
        """The "poor fit" note naming gyro ``name`` when the model is rejected or misses the curve."""
        outside = self.tau[~self.in_band] if self.in_band is not None else np.empty(0)
        if not self.rejected and outside.size == 0:
            return None
        parts = []
        if self.rejected:
            parts.append(
                f"{name}: poor fit: the noise model is rejected (chi2 = {self.chi2:.4g} for {self.dof} dof, "
                f"p = {self.p_value:.2g} < {P_REJECT:g}); the uncertainties are scaled by {self.scale:.3g}"
            )
        else:
            parts.append(f"{name}: poor fit: the model leaves the curve's 99.9 % band")
        if self.dropped:
            parts.append(
                "left out because alone they rise above the curve: "
                + ", ".join(TERM_INFO[n].symbol for n in self.dropped)
            )
        if outside.size:
            lo, hi = self.claimed_tau
            parts.append(
                "the model leaves the curve's 99.9 % band at tau = "
                + ", ".join(f"{t:.3g}" for t in outside)
                + " s"
                + (f"; it describes the curve only from {lo:.3g} to {hi:.3g} s" if np.isfinite(lo) else "")
            )
        return "; ".join(parts)

    def contributions(self, tau: np.ndarray) -> dict[str, np.ndarray]:
        """Allan deviation [deg/s] of each fitted term alone at ``tau`` [s]."""
        tau = np.asarray(tau, dtype=float)
        return {n: np.sqrt(self.coef2[i] * TERM_INFO[n].avar_basis(tau)) for i, n in enumerate(TERMS)}

    def filter_reduction(self, tau: np.ndarray) -> np.ndarray:
        """The Allan variance [(deg/s)^2] the output filter removes at ``tau`` [s] (0 when not fitted)."""
        return self.coef2[_FILTER] * np.asarray(tau, dtype=float) ** -2.0

    def model_adev(self, tau: np.ndarray) -> np.ndarray:
        """Allan deviation [deg/s] of the fitted model at ``tau`` [s]; NaN where the output filter's
        tail (an expansion valid past the taus fitted) would make the variance non-positive."""
        avar = _design(np.atleast_1d(np.asarray(tau, dtype=float))) @ self.coef2
        return np.sqrt(np.where(avar > 0, avar, np.nan))


@dataclass(frozen=True)
class _LogProblem:
    """The log-space fit over fixed points: design ``a``, bias-corrected log estimates ``ln_y``, the
    inverse ``white`` of the lower Cholesky factor of their covariance and their sigmas ``sd``.

    Whitening is a product with the (small) inverse factor done by ``einsum``, which never calls the
    threaded BLAS: on a loaded machine OpenBLAS' triangular solves of these 20 x 20 systems stalled
    for 10 ms each, thousands of times per fit.
    """

    a: np.ndarray
    ln_y: np.ndarray
    white: np.ndarray
    sd: np.ndarray

    def whiten(self, x: np.ndarray) -> np.ndarray:
        return np.einsum("ij,j...->i...", self.white, x)

    def chi2(self, mu: np.ndarray) -> float:
        if not np.all(mu > 0):
            return np.inf
        r = self.whiten(self.ln_y - np.log(mu))
        return float(r @ r)

    def fit(self, active: list[int], fixed: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Squared coefficients (all five) minimising the chi-square over the ``active`` terms,
        the others zero or held at ``fixed``; returns them and the chi-square.

        Gauss-Newton on ``ln(a c)``: each step is the NNLS of the model linearised about the current
        one (the first about the estimates themselves), shortened while it does not lower the chi-square.
        """
        base = np.zeros(self.a.shape[1]) if fixed is None else fixed.copy()
        base[active] = 0.0
        offset = self.a @ base
        a_s = self.a[:, active]
        mu = np.exp(self.ln_y)  # the first linearisation point: the points themselves
        c = np.zeros(len(active))
        chi = np.inf
        for _ in range(_GN_STEPS):
            target = self.ln_y - np.log(mu) + (mu - offset) / mu
            step_c = _nnls_scaled(self.whiten(a_s / mu[:, None]), self.whiten(target))
            for shrink in (1.0, 0.5, 0.25, 0.125, 0.0625):
                trial = c + shrink * (step_c - c) if np.isfinite(chi) else step_c
                mu_t = offset + a_s @ trial
                chi_t = self.chi2(mu_t)
                if chi_t <= chi and np.isfinite(chi_t):
                    break
            if not chi_t <= chi or not np.isfinite(chi_t):
                break
            done = chi - chi_t <= _GN_TOL * max(chi_t, 1.0)
            c, mu, chi = trial, mu_t, chi_t
            if done:
                break
        out = base
        out[active] = c
        return out, chi

    def normal(self, coef2: np.ndarray, terms: list[int]) -> np.ndarray:
        """Gauss-Newton normal matrix of ``terms`` about the model ``coef2``."""
        jw = self.whiten(self.a[:, terms] / (self.a @ coef2)[:, None])
        return jw.T @ jw


@lru_cache(maxsize=64)
def _pure_edf(m: tuple[int, ...], n_phase: tuple[int, ...]) -> np.ndarray:
    """Greenhall's EDF of each term alone at each averaging factor, shape (len(m), 5)."""
    alphas = [-2 if TERM_INFO[n].alpha is None else TERM_INFO[n].alpha for n in TERMS]
    return np.array([[greenhall_edf(al, mi, ni) for al in alphas] for mi, ni in zip(m, n_phase)])


def _model_edf(pure_edf: np.ndarray, a: np.ndarray, coef2: np.ndarray) -> np.ndarray:
    """EDF of the estimates under the model ``coef2``: the terms' EDFs mixed by their share of the
    variance, as if their estimation errors were fully correlated, ``1/sqrt(edf) = sum share/sqrt(edf)``."""
    parts = a[:, : len(TERMS)] * np.maximum(coef2[: len(TERMS)], 0.0)
    total = parts.sum(axis=1)
    if not np.all(total > 0):
        return pure_edf[:, TERMS.index("angle_random_walk")]
    return 1.0 / ((parts / total[:, None]) / np.sqrt(pure_edf)).sum(axis=1) ** 2


def _problem(corr, a: np.ndarray, y: np.ndarray, edf: np.ndarray, coef2: np.ndarray) -> _LogProblem:
    """The log-space problem with the EDF ``edf`` and the correlation of the model ``coef2``."""
    ln_y = np.log(y) - (scipy.special.digamma(edf / 2) - np.log(edf / 2))
    sd = np.sqrt(scipy.special.polygamma(1, edf / 2))
    cov = (np.eye(len(y)) if corr is None else corr.matrix(coef2)) * np.outer(sd, sd)
    chol = scipy.linalg.cholesky(cov + np.diag(1e-10 * sd**2), lower=True)
    white = scipy.linalg.solve_triangular(chol, np.eye(len(y)), lower=True)
    return _LogProblem(a, ln_y, white, sd)


def _subset_fits(problem: _LogProblem) -> dict[tuple[int, ...], tuple]:
    """Every allowed subset of the terms (rate ramp only with rate random walk) fitted."""
    fits = {}
    for size in range(1, _COLUMNS + 1):
        for subset in itertools.combinations(range(_COLUMNS), size):
            if (_RAMP in subset and _RRW not in subset) or (
                _FILTER in subset and (_N not in subset or _Q in subset)
            ):
                continue
            fits[subset] = problem.fit(list(subset))
    return fits


def _choose(fits: dict[tuple[int, ...], tuple], detection_chi2: float, banned=frozenset()) -> list[int]:
    """The terms of the subset minimising ``chi2 + detection_chi2 * size``, among the subsets
    without a ``banned`` term."""

    def support(subset: tuple[int, ...]) -> tuple[int, ...]:
        """The terms a subset's non-negative fit really uses (some may come out at zero)."""
        return tuple(k for k in subset if fits[subset][0][k] > 0)

    # a fit whose rate random walk came out at zero while the ramp did not is the excluded R-alone model
    def valid(subset: tuple[int, ...]) -> bool:
        used = support(subset)
        return (_RAMP not in used or _RRW in used) and (_FILTER not in used or _N in used)

    allowed = [s for s in fits if valid(s) and not set(s) & set(banned)]
    if not allowed:
        return []
    best = min(allowed, key=lambda s: fits[s][1] + detection_chi2 * len(support(s)))
    return list(support(best))


def _outside(problem: _LogProblem, coef2: np.ndarray) -> np.ndarray:
    """Whether each point lies outside the curve's band of the model ``coef2``."""
    return np.abs(problem.ln_y - np.log(problem.a @ coef2)) > Z_BAND * problem.sd


def _above_band(
    problem: _LogProblem, fits: dict, active: list[int], detection_chi2: float, banned: dict
) -> int | None:
    """The identified term that makes the model miss the curve, or None.

    A candidate's own contribution rises above the curve's band at a point where the model lies above
    the band; it is the culprit when the model chosen without it leaves the band at fewer points
    (the term bought a level the data do not have instead of describing them). Of several, the one
    with the largest share of the model where it rises above the curve.
    """
    coef2 = fits[tuple(active)][0]
    mu = problem.a @ coef2
    above = (np.log(mu) - problem.ln_y) > Z_BAND * problem.sd
    misses = int(_outside(problem, coef2).sum())
    worst, where = None, 0.0
    for k in active:
        own = problem.a[:, k] * coef2[k]
        over = above & (np.log(np.maximum(own, 1e-300)) > problem.ln_y + Z_BAND * problem.sd)
        if not over.any():
            continue
        without = _choose(fits, detection_chi2, banned={*banned, k})
        if not without or int(_outside(problem, fits[tuple(without)][0]).sum()) >= misses:
            continue
        share = float(np.max(own[over] / mu[over]))
        if share > where:
            worst, where = k, share
    return worst


def _band_bound(problem: _LogProblem, k: int) -> float:
    """The largest squared coefficient of term ``k`` whose contribution stays within the curve's
    band at every point."""
    upper = np.exp(problem.ln_y + Z_BAND * problem.sd)
    basis = problem.a[:, k]
    return float(np.min(upper[basis > 0] / basis[basis > 0]))


def _profile_bound(
    problem: _LogProblem, active: list[int], k: int, free: tuple, sigma_k: float, bound_chi2: float
) -> float:
    """Squared coefficient of term ``k`` where the best fit of ``active`` with ``k`` held there has a
    chi-square ``bound_chi2`` above the minimum over ``k`` freed (``free``: that fit)."""
    c_free, chi_min = free
    start = float(c_free[k])
    target = chi_min + bound_chi2

    def excess(v: float) -> float:
        fixed = np.zeros(_COLUMNS)
        fixed[k] = v
        return problem.fit(active, fixed)[1] - target

    step = sigma_k if np.isfinite(sigma_k) and sigma_k > 0 else max(start, 1e-30)
    lo, hi = start, start + 2.0 * step
    for _ in range(200):
        if excess(hi) > 0:
            return float(scipy.optimize.brentq(excess, lo, hi, rtol=1e-4))
        lo, hi = hi, start + 2.0 * (hi - start)
    return np.inf


def _coefficient(name: str, c: float, sigma_c: float, bound_c: float | None) -> Coefficient:
    """A customary-unit coefficient from a squared coefficient ``c`` and its 1-sigma, or (for a term
    left out) from the upper bound ``bound_c`` of its square."""
    t = TERM_INFO[name]
    if bound_c is None:
        if not (c > 0 and np.isfinite(sigma_c)):
            return Coefficient(None, None, None, t.unit)
        root = np.sqrt(c)
        return Coefficient(
            float(root * t.to_customary), float(sigma_c / (2 * root) * t.to_customary), None, t.unit
        )
    if not np.isfinite(bound_c):
        return Coefficient(None, None, None, t.unit)
    return Coefficient(None, None, float(np.sqrt(max(bound_c, 0.0)) * t.to_customary), t.unit)


def _filter_coefficient(coef2: np.ndarray, sigma: np.ndarray, bound: float | None) -> Coefficient:
    """The output filter's time constant ``Tc = 2 F / (3 N^2)`` [s] from the fitted F and N^2."""
    n2 = coef2[_N]
    if not n2 > 0:
        return Coefficient(None, None, None, FILTER_UNIT)
    if bound is None:
        if not (coef2[_FILTER] > 0 and np.isfinite(sigma[_FILTER])):
            return Coefficient(None, None, None, FILTER_UNIT)
        tc = 2.0 * coef2[_FILTER] / (3.0 * n2)
        rel = np.hypot(sigma[_FILTER] / coef2[_FILTER], np.nan_to_num(sigma[_N] / n2))
        return Coefficient(float(tc), float(tc * rel), None, FILTER_UNIT)
    if not np.isfinite(bound):
        return Coefficient(None, None, None, FILTER_UNIT)
    return Coefficient(None, None, float(2.0 * max(bound, 0.0) / (3.0 * n2)), FILTER_UNIT)


def _fitted_points(allan, tau_range: tuple[float, float] | None) -> np.ndarray:
    """Indices of the usable points, inside ``tau_range`` [s] when one is given."""
    idx = _usable(allan)
    if idx.size == 0:
        raise DataError("no usable Allan deviation point to fit the noise terms")
    if tau_range is not None:
        lo, hi = sorted(float(v) for v in tau_range)
        inside = (allan.tau[idx] >= lo * (1 - 1e-9)) & (allan.tau[idx] <= hi * (1 + 1e-9))
        if inside.sum() < 2:
            raise DataError(f"fewer than 2 Allan deviation points between tau = {lo:g} s and {hi:g} s to fit")
        return idx[inside]
    return idx


def fit_joint(
    allan,
    *,
    detection_chi2: float = _DETECTION_CHI2,
    correlated: bool = True,
    tau_range: tuple[float, float] | None = None,
    auto_bandwidth: bool = True,
) -> JointFit:
    """Fit the five-term Allan variance model to an Allan deviation of a rate in deg/s.

    The subsets of the terms are fitted in log space with one covariance (that of the full model);
    the chosen one minimises ``chi2 + detection_chi2 * terms`` (see the module docstring).

    Parameters
    ----------
    allan : an ``AllanResult`` with confidence intervals (``edf`` not ``None``), best on the octave grid.
    detection_chi2 : the chi-square a term must gain to enter the model.
    correlated : use the correlation between taus (``False``: the naive weighted fit that treats the
        points as independent, kept to show how much it underestimates the uncertainties).
    tau_range : ``(tau_min, tau_max)`` [s]: fit only these taus (set by hand; no automatic cut).
    auto_bandwidth : without ``tau_range``, leave out the short taus bent by the sensor's output
        filter (see :mod:`vgyro_gui.core.noise.quality`).

    Returns
    -------
    JointFit
        The coefficients; a term the data cannot resolve is not identified (value ``None``) with its
        profile upper bound.

    Raises
    ------
    DataError
        No usable point, or fewer than 2 in ``tau_range``.
    """
    idx = _fitted_points(allan, tau_range)
    rate_hz = _rate_hz(allan)
    corr = correlation_for(allan.m[idx], rate_hz) if correlated else None
    if tau_range is not None or not auto_bandwidth:
        fit = _fit_points(allan, idx, corr, detection_chi2)
        return replace(fit, tau_range=None if tau_range is None else tuple(sorted(map(float, tau_range))))
    cut = bandwidth_cut(allan)
    first = 0 if cut is None else int(np.searchsorted(idx, cut.first))
    fit = _fit_points(allan, idx[first:], _sub(corr, first, idx.size), detection_chi2)
    # a filter's missing power reaches past the slope test: the shortest taus left out one by one
    # while the fit is rejected with the shortest below the model's band, at least half of the points
    # kept; kept only if the fit then passes
    more, trial = first, fit
    while trial.rejected and trial.residual_z[0] < -Z_BAND and 2 * (idx.size - more - 1) >= idx.size:
        more += 1
        trial = _fit_points(allan, idx[more:], _sub(corr, more, idx.size), detection_chi2)
        if not trial.rejected:
            reason = (
                f"the fit from {allan.tau[idx[first]]:.3g} s was rejected, the fit from "
                f"{allan.tau[idx[more]]:.3g} s is not"
            )
            return replace(trial, cut=BandwidthCut(int(idx[more]), float(allan.tau[idx[more]]), reason))
    return replace(fit, cut=cut)


def _sub(corr, start: int, stop: int):
    """The correlation of the points ``start:stop`` (None stays None)."""
    return None if corr is None else corr.subset(np.arange(start, stop))


def _fit_points(allan, idx: np.ndarray, corr, detection_chi2: float) -> JointFit:
    """The joint fit over the points ``idx`` with the correlation ``corr`` of their estimates."""
    tau, m, edf = allan.tau[idx], allan.m[idx], allan.edf[idx]
    y = allan.adev[idx] ** 2
    a = _design(tau)
    rate_hz = _rate_hz(allan)
    pure_edf = _pure_edf(tuple(int(v) for v in m), tuple(int(v) for v in allan.n[idx] + 2 * m))
    everything = [k for k in range(_COLUMNS) if k != _FILTER]
    coef2 = _problem(None, a, y, edf, np.zeros(_COLUMNS)).fit(everything)[0]
    for _ in range(_PASSES):
        problem = _problem(corr, a, y, _model_edf(pure_edf, a, coef2), coef2)
        full, _ = problem.fit(everything)
        settled = np.allclose(full, coef2, rtol=1e-3, atol=0.0)
        coef2 = full
        if settled:
            break
    fits = _subset_fits(problem)
    active = _choose(fits, detection_chi2)
    phi = dispersion(fits[tuple(active)][1], int(idx.size - len(active)))
    dropped: dict[int, float] = {}
    if phi > 1.0:  # rejected: a term must gain phi times as much, and none may rise above the curve
        active = _choose(fits, detection_chi2 * phi)
        while (k := _above_band(problem, fits, active, detection_chi2 * phi, dropped)) is not None:
            dropped[k] = _band_bound(problem, k)
            active = _choose(fits, detection_chi2 * phi, banned=dropped)
    coef2, chi2 = fits[tuple(active)]
    sigma = np.full(_COLUMNS, np.nan)
    bounds: dict[int, float | None] = dict.fromkeys(active)
    inv = _scaled_inverse(problem.normal(coef2, active))
    if inv is not None:
        sigma[active] = np.sqrt(np.diag(inv))
    for k in sorted(set(range(_COLUMNS)) - set(active)):
        sub = sorted([*active, k])
        free = fits[tuple(sub)] if tuple(sub) in fits else problem.fit(sub)
        inv_k = _scaled_inverse(problem.normal(free[0], sub))
        if inv_k is not None:
            sigma[k] = np.sqrt(inv_k[sub.index(k), sub.index(k)])
        bound = _profile_bound(problem, active, k, free, sigma[k], _BOUND_CHI2 * phi)
        bounds[k] = min(bound, dropped[k]) if k in dropped else bound
    dof = int(idx.size - len(active))
    phi = max(phi, dispersion(chi2, dof))
    sigma *= np.sqrt(phi)
    terms = NoiseTerms(**{n: _coefficient(n, coef2[i], sigma[i], bounds[i]) for i, n in enumerate(TERMS)})
    z = (problem.ln_y - np.log(a @ coef2)) / problem.sd
    return JointFit(
        terms,
        coef2,
        sigma,
        tau,
        rate_hz,
        chi2,
        dof,
        p_value(chi2, dof),
        float(np.sqrt(phi)),
        z,
        np.abs(z) <= Z_BAND,
        dropped=tuple(TERMS[k] for k in sorted(dropped)),
        output_filter=_filter_coefficient(coef2, sigma, bounds[_FILTER]),
        log_sigma=problem.sd,
    )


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
    p_value : upper-tail probability of ``chi2`` for ``n_points - 1`` dof; below ``quality.P_REJECT``
        the slope is rejected (:attr:`rejected`) and the sigma is scaled by ``sqrt(chi2 / dof)``.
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
    p_value: float = float("nan")

    @property
    def dof(self) -> int:
        return self.n_points - 1

    @property
    def rejected(self) -> bool:
        """Whether the data reject the term's slope over the range (p below ``quality.P_REJECT``)."""
        return bool(np.isfinite(self.p_value) and self.p_value < P_REJECT)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {
            "term": self.term,
            "tau_min_s": self.tau_min,
            "tau_max_s": self.tau_max,
            "n_points": self.n_points,
            "chi2": self.chi2,
            "dof": self.dof,
            "p_value": self.p_value if np.isfinite(self.p_value) else None,
            "rejected": self.rejected,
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
    scale = np.sqrt(dispersion(chi2, int(idx.size) - 1))
    coefficient = Coefficient(value, value * np.sqrt(var) * scale, None, t.unit)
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
        p_value(chi2, int(idx.size) - 1),
    )
