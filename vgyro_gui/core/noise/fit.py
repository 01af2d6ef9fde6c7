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
    gain ``quality.DETECTION_CHI2`` = 4, a one-sided 2-sigma detection for a coefficient bounded at
    0); bias instability must then pass :mod:`vgyro_gui.core.noise.resolved`'s likelihood-ratio test
    against white noise in its place (a short record's bend is not a floor). Rate ramp enters only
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
    :mod:`vgyro_gui.core.noise.range_fit` (re-exported here).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from vgyro_gui.core.allan.confidence import greenhall_edf
from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.noise.joint_model import (
    FILTER_COLUMN,
    FILTER_KEY,
    FILTER_UNIT,
    N_COLUMNS,
    SINUSOID_KEY,
    SINUSOID_UNIT,
    JointFit,
    design,
)
from vgyro_gui.core.noise.quality import (
    DETECTION_CHI2,
    Z_BAND,
    BandwidthCut,
    bandwidth_cut,
    dispersion,
    p_value,
)
from vgyro_gui.core.noise.range_fit import RangeFit, fit_range, sampling_rate, usable_points
from vgyro_gui.core.noise.resolved import b_evidence, floor_rival_gain, resolved, rival_gain
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError

__all__ = [
    "FILTER_KEY",
    "FILTER_UNIT",
    "SINUSOID_KEY",
    "SINUSOID_UNIT",
    "JointFit",
    "RangeFit",
    "fit_joint",
    "fit_range",
]

#: at most this many refreshes of the covariance from the full model (it settles in 2-3)
_PASSES = 5
#: a not-identified term's upper bound: where the profile chi-square is this much above its minimum
_BOUND_CHI2 = 4.0
#: Gauss-Newton steps per fit, and the relative chi-square change that ends them
_GN_STEPS = 40
_GN_TOL = 1e-10
_RRW, _RAMP = TERMS.index("rate_random_walk"), TERMS.index("rate_ramp")
_Q, _N = TERMS.index("quantization"), TERMS.index("angle_random_walk")


def _nnls_scaled(a: np.ndarray, y: np.ndarray) -> np.ndarray:
    """NNLS with unit-norm columns (the basis spans many decades); zero columns give zero."""
    import scipy.linalg
    import scipy.optimize
    import scipy.special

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
class _LogProblem:
    """The log-space fit over fixed points: design ``a``, bias-corrected log estimates ``ln_y``, the
    inverse ``white`` of the lower Cholesky factor of their covariance and their sigmas ``sd``; and
    the spectrum's measurement ``prior`` of each tone's squared amplitude with its sigma ``prior_sd``
    (NaN and inf for the terms): a tone's coefficient is fitted to both, the Allan variance and the
    spectrum (a weak tone's column alone would trade against N: see :func:`fit_joint`).

    Whitening is a product with the (small) inverse factor done by ``einsum``, which never calls the
    threaded BLAS: on a loaded machine OpenBLAS' triangular solves of these 20 x 20 systems stalled
    for 10 ms each, thousands of times per fit.
    """

    a: np.ndarray
    ln_y: np.ndarray
    white: np.ndarray
    sd: np.ndarray
    prior: np.ndarray
    prior_sd: np.ndarray

    def prior_chi2(self, active: list[int], c: np.ndarray) -> float:
        """The chi-square of the coefficients ``c`` of the ``active`` columns against the spectrum's."""
        z = (c - self.prior[active]) / self.prior_sd[active]
        return float(np.sum(z[np.isfinite(z)] ** 2))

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
        measured = np.isfinite(self.prior_sd[active])
        rows = np.eye(len(active))[measured] / self.prior_sd[active][measured, None]
        row_target = self.prior[active][measured] / self.prior_sd[active][measured]
        for _ in range(_GN_STEPS):
            target = self.ln_y - np.log(mu) + (mu - offset) / mu
            step_c = _nnls_scaled(
                np.vstack([self.whiten(a_s / mu[:, None]), rows]), np.r_[self.whiten(target), row_target]
            )
            for shrink in (1.0, 0.5, 0.25, 0.125, 0.0625):
                trial = c + shrink * (step_c - c) if np.isfinite(chi) else step_c
                mu_t = offset + a_s @ trial
                chi_t = self.chi2(mu_t) + self.prior_chi2(active, trial)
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
        """Gauss-Newton normal matrix of ``terms`` about the model ``coef2`` (with the spectrum's
        information on the tones)."""
        jw = self.whiten(self.a[:, terms] / (self.a @ coef2)[:, None])
        return jw.T @ jw + np.diag(np.nan_to_num(self.prior_sd[terms] ** -2.0))


@lru_cache(maxsize=64)
def _pure_edf(m: tuple[int, ...], n_phase: tuple[int, ...]) -> np.ndarray:
    """Greenhall's EDF of each term alone at each averaging factor, shape (len(m), 5)."""
    alphas = [-2 if (a := TERM_INFO[n].alpha) is None else a for n in TERMS]
    return np.array([[greenhall_edf(al, mi, ni) for al in alphas] for mi, ni in zip(m, n_phase)])


def _model_edf(pure_edf: np.ndarray, a: np.ndarray, coef2: np.ndarray) -> np.ndarray:
    """EDF of the estimates under the model ``coef2``: the terms' EDFs mixed by their share of the
    variance, as if their estimation errors were fully correlated, ``1/sqrt(edf) = sum share/sqrt(edf)``."""
    parts = a[:, : len(TERMS)] * np.maximum(coef2[: len(TERMS)], 0.0)
    total = parts.sum(axis=1)
    if not np.all(total > 0):
        return pure_edf[:, TERMS.index("angle_random_walk")]
    return 1.0 / ((parts / total[:, None]) / np.sqrt(pure_edf)).sum(axis=1) ** 2


def _problem(
    corr, a: np.ndarray, y: np.ndarray, edf: np.ndarray, coef2: np.ndarray, tones: tuple
) -> _LogProblem:
    """The log-space problem with the EDF ``edf``, the correlation of the model ``coef2`` and the
    spectrum's measurement of the ``tones``' amplitudes."""
    import scipy.linalg
    import scipy.optimize
    import scipy.special

    ln_y = np.log(y) - (scipy.special.digamma(edf / 2) - np.log(edf / 2))
    sd = np.sqrt(scipy.special.polygamma(1, edf / 2))
    cov = (np.eye(len(y)) if corr is None else corr.matrix(coef2)) * np.outer(sd, sd)
    chol = scipy.linalg.cholesky(cov + np.diag(1e-10 * sd**2), lower=True)
    white = scipy.linalg.solve_triangular(chol, np.eye(len(y)), lower=True)
    amplitude = np.array([t.amplitude for t in tones])
    sigma = np.array([t.amplitude_sigma for t in tones])
    measured = np.isfinite(sigma) & (amplitude > 0)  # a tone without a measured amplitude: no prior
    tone_sd = np.full(len(tones), np.inf)
    tone_sd[measured] = 2.0 * amplitude[measured] * sigma[measured]
    prior = np.r_[np.full(N_COLUMNS, np.nan), amplitude**2]
    prior_sd = np.r_[np.full(N_COLUMNS, np.inf), tone_sd]
    return _LogProblem(a, ln_y, white, sd, prior, prior_sd)


def _subset_fits(problem: _LogProblem) -> dict[tuple[int, ...], tuple]:
    """Every allowed subset of the terms (rate ramp only with rate random walk) fitted, each with
    every tone's column (a tone is in the model once the spectrum has found it)."""
    fits = {}
    tones = tuple(range(N_COLUMNS, problem.a.shape[1]))
    for size in range(1, N_COLUMNS + 1):
        for subset in itertools.combinations(range(N_COLUMNS), size):
            if (_RAMP in subset and _RRW not in subset) or (
                FILTER_COLUMN in subset and (_N not in subset or _Q in subset)
            ):
                continue
            fits[subset + tones] = problem.fit(list(subset + tones))
    return fits


def _choose(fits: dict[tuple[int, ...], tuple], detection_chi2: float, banned=frozenset()) -> list[int]:
    """The terms of the subset minimising ``chi2 + detection_chi2 * size``, among the subsets
    without a ``banned`` term."""

    def support(subset: tuple[int, ...]) -> tuple[int, ...]:
        """The terms a subset's non-negative fit really uses (some may come out at zero)."""
        return tuple(k for k in subset if fits[subset][0][k] > 0 or k >= N_COLUMNS)  # tones stay

    # a fit whose rate random walk came out at zero while the ramp did not is the excluded R-alone model;
    # one whose every term came out at zero is no model (it was the KeyError () of a garbled record)
    def valid(subset: tuple[int, ...]) -> bool:
        used = support(subset)
        return (
            any(k < N_COLUMNS for k in used)
            and (_RAMP not in used or _RRW in used)
            and (FILTER_COLUMN not in used or _N in used)
        )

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
    for k in (k for k in active if k < N_COLUMNS):  # a tone is the spectrum's, never left out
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
    import scipy.linalg
    import scipy.optimize
    import scipy.special

    c_free, chi_min = free
    start = float(c_free[k])

    def held(v: float) -> float:
        fixed = np.zeros(problem.a.shape[1])
        fixed[k] = v
        return problem.fit(active, fixed)[1]

    # the fit held at the free value can end above the free fit's minimum (Gauss-Newton stops at a
    # slightly different point on a bumpy curve, e.g. a slow thermal cycle): the bound is counted
    # from the higher of the two, so that the search starts below its target
    target = max(chi_min, held(start)) + bound_chi2

    def excess(v: float) -> float:
        return held(v) - target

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


#: the term sharing each one's tau^-2 basis with the other sign
_PARTNER = {_Q: FILTER_COLUMN, FILTER_COLUMN: _Q}


def _filter_coefficient(coef2: np.ndarray, sigma: np.ndarray, bound: float | None) -> Coefficient:
    """The output filter's time constant ``Tc = 2 F / (3 N^2)`` [s] from the fitted F and N^2."""
    n2 = coef2[_N]
    if not n2 > 0:
        return Coefficient(None, None, None, FILTER_UNIT)
    if bound is None:
        if not (coef2[FILTER_COLUMN] > 0 and np.isfinite(sigma[FILTER_COLUMN])):
            return Coefficient(None, None, None, FILTER_UNIT)
        tc = 2.0 * coef2[FILTER_COLUMN] / (3.0 * n2)
        rel = np.hypot(sigma[FILTER_COLUMN] / coef2[FILTER_COLUMN], np.nan_to_num(sigma[_N] / n2))
        return Coefficient(float(tc), float(tc * rel), None, FILTER_UNIT)
    if not np.isfinite(bound):
        return Coefficient(None, None, None, FILTER_UNIT)
    return Coefficient(None, None, float(2.0 * max(bound, 0.0) / (3.0 * n2)), FILTER_UNIT)


def _fitted_points(allan, tau_range: tuple[float, float] | None) -> np.ndarray:
    """Indices of the usable points, inside ``tau_range`` [s] when one is given."""
    idx = usable_points(allan)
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
    detection_chi2: float = DETECTION_CHI2,
    correlated: bool = True,
    tau_range: tuple[float, float] | None = None,
    auto_bandwidth: bool = True,
    tones: tuple = (),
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
    tones : :class:`~vgyro_gui.core.tones.Tone` s found in the rate's spectrum: each adds IEEE Std
        952's sinusoidal term at its frequency to every model (see :mod:`vgyro_gui.core.tones`), its
        squared amplitude fitted to the Allan variance *and* to the spectrum's measurement of it
        (``Tone.amplitude``, ``amplitude_sigma``: one more datum, in the chi-square and the dof).
        A weak tone's Allan variance is a small share at every tau, so a free column there buys
        whatever misfit its shape allows: the 1.3 Hz wide 10.8 Hz hump of an ADIS16405's acc_z took
        4 times its spectral power and put N 3 % above the curve; weighed by the spectrum it takes
        1.1 times, N within 1 %. A strong tone (the gyro's 20 Hz hump) is set by the Allan variance.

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
    rate_hz = sampling_rate(allan)
    corr = correlation_for(allan.m[idx], rate_hz) if correlated else None
    if tau_range is not None or not auto_bandwidth:
        fit = _fit_points(allan, idx, corr, detection_chi2, tones)
        low, high = (None, None) if tau_range is None else sorted(map(float, tau_range))
        fit = replace(fit, tau_range=None if low is None or high is None else (low, high))
        return resolved(fit)
    cut = bandwidth_cut(allan)
    first = 0 if cut is None else int(np.searchsorted(idx, cut.first))
    fit = _fit_points(allan, idx[first:], _sub(corr, first, idx.size), detection_chi2, tones)
    # a filter's missing power reaches past the slope test: the shortest taus left out one by one
    # while the fit is rejected with the shortest below the model's band, at least half of the points
    # kept; kept only if the fit then passes
    more, trial = first, fit
    while trial.rejected and trial.residual_z[0] < -Z_BAND and 2 * (idx.size - more - 1) >= idx.size:  # type: ignore[index]
        more += 1
        trial = _fit_points(allan, idx[more:], _sub(corr, more, idx.size), detection_chi2, tones)
        if not trial.rejected:
            reason = (
                f"the fit from {allan.tau[idx[first]]:.3g} s was rejected, the fit from "
                f"{allan.tau[idx[more]]:.3g} s is not"
            )
            cut_more = BandwidthCut(int(idx[more]), float(allan.tau[idx[more]]), reason)
            return resolved(replace(trial, cut=cut_more))
    return resolved(replace(fit, cut=cut))


def _sub(corr, start: int, stop: int):
    """The correlation of the points ``start:stop`` (None stays None)."""
    return None if corr is None else corr.subset(np.arange(start, stop))


def _fit_points(allan, idx: np.ndarray, corr, detection_chi2: float, tones: tuple = ()) -> JointFit:
    """The joint fit over the points ``idx`` with the correlation ``corr`` of their estimates."""
    tau, m, edf = allan.tau[idx], allan.m[idx], allan.edf[idx]
    y = allan.adev[idx] ** 2
    rate_hz = sampling_rate(allan)
    a = design(tau, tones, rate_hz)
    pure_edf = _pure_edf(tuple(int(v) for v in m), tuple(int(v) for v in allan.n[idx] + 2 * m))
    everything = [k for k in range(a.shape[1]) if k != FILTER_COLUMN]
    coef2 = _problem(None, a, y, edf, np.zeros(N_COLUMNS), tones).fit(everything)[0]
    for _ in range(_PASSES):
        problem = _problem(corr, a, y, _model_edf(pure_edf, a, coef2), coef2, tones)
        full, _ = problem.fit(everything)
        settled = np.allclose(full, coef2, rtol=1e-3, atol=0.0)
        coef2 = full
        if settled:
            break
    fits = _subset_fits(problem)
    active = _choose(fits, detection_chi2)
    if not active:
        raise DataError(
            "no combination of the noise terms describes this Allan deviation (every fit is zero)"
        )
    # each tone the spectrum measured is one more datum (its prior row)
    measured = int(np.isfinite(problem.prior_sd).sum())
    phi = dispersion(fits[tuple(active)][1], int(idx.size + measured - len(active)))
    dropped: dict[int, float] = {}
    if phi > 1.0:  # rejected: a term must gain phi times as much, and none may rise above the curve
        active = _choose(fits, detection_chi2 * phi)
        while (k := _above_band(problem, fits, active, detection_chi2 * phi, dropped)) is not None:
            dropped[k] = _band_bound(problem, k)
            active = _choose(fits, detection_chi2 * phi, banned=dropped)
    coef2, chi2 = fits[tuple(active)]
    evidence = b_evidence(problem.fit, fits, active, N_COLUMNS) / phi
    sigma = np.full(a.shape[1], np.nan)
    bounds: dict[int, float | None] = dict.fromkeys(active)
    inv = _scaled_inverse(problem.normal(coef2, active))
    if inv is not None:
        sigma[active] = np.sqrt(np.diag(inv))
    for k in sorted(set(range(N_COLUMNS)) - set(active)):
        sub = sorted([*active, k])
        free = fits[tuple(sub)] if tuple(sub) in fits else problem.fit(sub)
        inv_k = _scaled_inverse(problem.normal(free[0], sub))
        if inv_k is not None:
            sigma[k] = np.sqrt(inv_k[sub.index(k), sub.index(k)])
        if {k, _PARTNER.get(k)} & set(active) == {_PARTNER.get(k)}:
            bounds[k] = np.inf  # Q and the filter tail share tau^-2: only their difference is measured
            continue
        bound = _profile_bound(problem, active, k, free, sigma[k], _BOUND_CHI2 * phi)
        bounds[k] = min(bound, dropped[k]) if k in dropped else bound
    dof = int(idx.size + measured - len(active))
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
        output_filter=_filter_coefficient(coef2, sigma, bounds[FILTER_COLUMN]),
        log_sigma=problem.sd,
        tones=tuple(tones),
        sinusoids=tuple(_amplitude(coef2[k], sigma[k]) for k in range(N_COLUMNS, a.shape[1])),
        b_evidence=evidence,
        b_rival_gain=rival_gain(fits) / phi,
        floor_rival_gain=floor_rival_gain(fits) / phi,
    )


def _amplitude(c: float, sigma_c: float) -> Coefficient:
    """A tone's amplitude ``Omega0`` [deg/s] and its 1-sigma from its fitted square ``c``."""
    if not (c > 0 and np.isfinite(sigma_c)):
        return Coefficient(None, None, None, SINUSOID_UNIT)
    root = float(np.sqrt(c))
    return Coefficient(root, float(sigma_c / (2 * root)), None, SINUSOID_UNIT)
