"""ARMA(p, q) models of a virtual gyroscope's output: the paper's two-stage least squares (Eq. 14-18),
exact maximum likelihood (:mod:`~vgyro_gui.core.fusion.arma_likelihood`; statsmodels' until round 13, now
the tests' reference), order selection, stationarity and invertibility.

Sign convention (the contract; the paper's Eq. 19, not Eq. 13)::

    x_t = m1 x_{t-1} + ... + mp x_{t-p} + eps_t + r1 eps_{t-1} + ... + rq eps_{t-q},   eps ~ N(0, sigma2)

with ``ar = (m1, ..., mp)`` and ``ma = (r1, ..., rq)``. Fits work on the demeaned series; the mean is kept
in :attr:`ArmaFit.mean` for predictions.

When the least-squares estimate is not stationary (an AR root on or inside the unit circle) or not
invertible (an MA root so), :func:`fit_arma` first reflects those roots into the admissible region
(z -> 1 / conj(z), :func:`reflect_roots`): for the MA polynomial this gives the same autocovariance
(the classic result), for the AR polynomial the same spectral shape. VG1's output is close to a random
walk, so its LS AR root often lands a hair inside the unit circle (measured: |z| = 0.9999983 on an 8 h
record); reflected it lies as far outside. The reflected model is kept (method ``"ls"``, the
reflection said in ``message``) unless it describes the data significantly worse than the LS estimate:
a likelihood-ratio test, ``n log(sigma2_reflected / sigma2_ls)`` against the chi-square 95 % point with
one degree of freedom per reflected root (n residuals; both variances of the exact residuals). Only then
does :func:`fit_arma` fall back to the maximum-likelihood fit, constrained to the stationary and
invertible region, started from the reflected model; ``message`` says so.

Gaps and long records: the series may hold NaN (gaps); the least-squares sums are taken over its
gap-free stretches, each on its own (no lagged product spans a gap), all of them in a few numpy calls
(:class:`~vgyro_gui.core.fusion.stretches.Stretches`: VG1's output over 1 h at 100 Hz with 1 % of the
rows missing, 1,134 stretches, fits in 0.08 s of CPU against 0.5 s for a loop over the stretches and
0.03 s without gaps; the estimates equal the loop's to ~1e-10 relative, the rounding of the sums'
order, and without gaps to the last bit). A series longer than
:data:`LS_MAX_SAMPLES` is fitted on a bounded sample of it, :data:`SAMPLE_BLOCKS` evenly spaced blocks
(:func:`bounded_sample`), so the fit's cost does not grow with the record; the maximum-likelihood fit
(a Kalman filter, which predicts over NaN) takes at most :data:`MLE_MAX_SAMPLES` from the
middle of the series (:data:`MLE_FALLBACK_SAMPLES` when it is the fallback), reports its progress per
likelihood evaluation, and stops when the progress callback raises ``Cancelled``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.fusion.arma_likelihood import maximum_likelihood
from vgyro_gui.core.fusion.stretches import Stretches
from vgyro_gui.core.progress import ProgressCallback, report
from vgyro_gui.errors import DataError

#: Order of the long AR model whose residuals stand in for eps in the least-squares fit.
LONG_AR_ORDER = 20
METHODS = ("ls", "mle")
#: the least-squares fit uses at most this many samples (2^20, ~2.9 h at 100 Hz) ...
LS_MAX_SAMPLES = 1 << 20
#: ... as this many evenly spaced blocks of a longer series
SAMPLE_BLOCKS = 16
#: the maximum-likelihood fit uses at most this many samples, from the middle of the series ...
MLE_MAX_SAMPLES = 1 << 17
#: ... and the fallback from an unstable least-squares fit at most this many (each of its 30-90
#: likelihood evaluations is a Kalman filter pass: ~1 ms per 16,384 samples on this machine, ~10 ms
#: with statsmodels' filter)
MLE_FALLBACK_SAMPLES = 1 << 14
#: iterations of the maximum-likelihood fit's optimizer (L-BFGS-B; statsmodels' default)
MLE_MAX_ITERATIONS = 50
#: likelihood evaluations a coefficient the progress of the maximum-likelihood fit counts to (each
#: iteration is p + q + 1 evaluations, the gradient by finite differences; measured on 2e5 simulated
#: samples: 32-34 for ARMA(1, 0), 76-208 for (2, 1), 150-325 for (2, 2))
MLE_EVALUATIONS_PER_COEFFICIENT = 50


@dataclass(frozen=True)
class ArmaFit:
    """A fitted ARMA(p, q) model, in the sign convention of the module docstring.

    Attributes
    ----------
    ar, ma : tuple of float
        AR coefficients (m1..mp) and MA coefficients (r1..rq).
    sigma2 : float
        Variance of eps, in the data's units squared (e.g. (deg/s)^2).
    method : str
        ``"ls"`` (two-stage least squares) or ``"mle"`` (exact maximum likelihood).
    order : tuple of int
        (p, q).
    aic, bic : float
        Information criteria (-2 log L + penalty) on the fitted samples.
    stationary, invertible : bool
        AR roots, resp. MA roots, strictly outside the unit circle.
    message : str
        What was checked and any fallback taken, for the user.
    mean : float
        Mean removed before fitting.
    """

    ar: tuple[float, ...]
    ma: tuple[float, ...]
    sigma2: float
    method: str
    order: tuple[int, int]
    aic: float
    bic: float
    stationary: bool
    invertible: bool
    message: str
    mean: float = 0.0

    @property
    def ar_polynomial(self) -> np.ndarray:
        """``[1, -m1, ..., -mp]``, the AR polynomial in the lag operator (scipy/statsmodels order)."""
        return np.r_[1.0, -np.asarray(self.ar, dtype=float)]

    @property
    def ma_polynomial(self) -> np.ndarray:
        """``[1, r1, ..., rq]``, the MA polynomial in the lag operator."""
        return np.r_[1.0, np.asarray(self.ma, dtype=float)]

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The innovations eps_t of the series ``x`` under this model (started from zero past)."""
        from scipy.signal import lfilter

        return lfilter(self.ar_polynomial, self.ma_polynomial, np.asarray(x, dtype=float) - self.mean)

    def one_step_prediction(self, x: np.ndarray) -> np.ndarray:
        """The model's one-step-ahead prediction of ``x`` (same length; for 'ARMA vs VG1' plots)."""
        x = np.asarray(x, dtype=float)
        return x - self.residuals(x)

    def acf(self, lags: int) -> np.ndarray:
        """The model's theoretical autocorrelation at lags 0..lags-1."""
        from statsmodels.tsa.arima_process import arma_acf

        return arma_acf(self.ar_polynomial, self.ma_polynomial, lags=lags)

    def simulate(self, samples: int, seed: int | None = None) -> np.ndarray:
        """A simulated series of ``samples`` values (with :attr:`mean` added), after a burn-in."""
        from scipy.signal import lfilter

        if not self.stationary:
            raise ValueError("cannot simulate a non-stationary ARMA model")
        slowest = max((abs(1 / z) for z in np.roots(self.ar_polynomial[::-1])), default=0.0)
        burn = 100 + int(40 / max(1e-3, -math.log(max(slowest, 1e-12))))
        eps = np.random.default_rng(seed).normal(scale=math.sqrt(self.sigma2), size=samples + burn)
        return lfilter(self.ma_polynomial, self.ar_polynomial, eps)[burn:] + self.mean


def _roots_outside_unit_circle(polynomial: np.ndarray) -> bool:
    """True when every root of ``polynomial`` (coefficients of L^0, L^1, ...) has modulus > 1."""
    if len(polynomial) < 2 or not np.any(polynomial[1:]):
        return True
    return bool(np.all(np.abs(np.roots(polynomial[::-1])) > 1.0 + 1e-12))


def _criteria(log_likelihood: float, parameters: int, samples: int) -> tuple[float, float]:
    return -2 * log_likelihood + 2 * parameters, -2 * log_likelihood + parameters * math.log(samples)


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """Inner product without BLAS (threaded BLAS calls on long vectors stall on a busy machine)."""
    return float(np.einsum("i,i->", a, b))


def _long_ar(stretches: Stretches, order: int) -> np.ndarray:
    """Least-squares AR(order) coefficients a (x_t ~ sum_j a_j x_{t-j}, t = order..N-1 of each stretch).

    The covariance-method normal equations: entry (j, k) sums x_{t-j} x_{t-k} over the fitted t, i.e.
    the lag |j - k| product summed over the whole stretch minus fewer than ``order`` terms at each end,
    so the 20 x 20 system costs order + 1 passes over the data (no N x order matrix, no BLAS). Each pass
    takes every stretch of a group at once (a row each, zero after its end, so no product spans two);
    the stretches' sums add up.
    """
    h = order
    gram = np.zeros((h, h))
    rhs = np.zeros(h)
    drop = np.arange(h)
    for rows, n in stretches.groups():
        width = rows.shape[1]
        for d in range(h + 1):
            products = rows[:, : width - d] * rows[:, d:]  # x_s x_{s+d}, s = 0..n-d-1 of each row
            total = np.add.reduce(products, axis=1)[:, None]
            head = _cumulated(products[:, :h])  # head[:, c]: the first c terms of each row
            tail = _cumulated(np.take_along_axis(products, (n - d - 1)[:, None] - drop, axis=1))  # the last c
            # Pair (j, k = j + d), 1 <= j, k <= h: s runs over [h - k, n - k), so h - k head, j tail drop.
            j = np.arange(1, h - d + 1)
            gram[j - 1, j + d - 1] += (total - head[:, h - d - j] - tail[:, j]).sum(axis=0)
            if d:  # sum of x_t x_{t-d} over t = h..n-1: s = t - d runs over [h - d, n - d)
                gram[j + d - 1, j - 1] = gram[j - 1, j + d - 1]
                rhs[d - 1] += float((total[:, 0] - head[:, h - d]).sum())
    return np.linalg.solve(gram, rhs)


def _cumulated(terms: np.ndarray) -> np.ndarray:
    """(S, c + 1): 0, then the running sums of each row of ``terms`` (S, c)."""
    return np.concatenate([np.zeros((terms.shape[0], 1)), np.cumsum(terms, axis=1)], axis=1)


def _regression(target: np.ndarray, columns: list[np.ndarray]) -> tuple[np.ndarray, float]:
    """Least squares of ``target`` on ``columns`` (a few, same length) by normal equations; returns the
    coefficients and the mean squared residual."""
    gram = np.array([[_dot(a, b) for b in columns] for a in columns])
    theta = np.linalg.solve(gram, np.array([_dot(a, target) for a in columns]))
    residual = target.copy()
    for coefficient, column in zip(theta, columns, strict=True):
        residual -= coefficient * column
    return theta, _dot(residual, residual) / residual.size


def bounded_sample(x: np.ndarray, max_samples: int | None = None, blocks: int | None = None) -> np.ndarray:
    """``x`` itself when it has at most ``max_samples`` (default :data:`LS_MAX_SAMPLES`) samples, else
    ``blocks`` (default :data:`SAMPLE_BLOCKS`) evenly spaced blocks of ``max_samples // blocks`` samples
    each, joined with a NaN between them (so that no fit treats two blocks as one stretch)."""
    max_samples = LS_MAX_SAMPLES if max_samples is None else max_samples
    blocks = SAMPLE_BLOCKS if blocks is None else blocks
    x = np.asarray(x, dtype=float).ravel()
    if x.size <= max_samples:
        return x
    size = max_samples // blocks
    starts = np.linspace(0, x.size - size, blocks).astype(int)
    out = np.full(blocks * (size + 1) - 1, np.nan)
    for i, a in enumerate(starts):
        out[i * (size + 1) : i * (size + 1) + size] = x[a : a + size]
    return out


def arma_samples_needed(p: int, q: int) -> int:
    """Fewest samples an ARMA(p, q) fit accepts: 10 per coefficient of the long AR model and the fit."""
    return 10 * (LONG_AR_ORDER + p + q)


def _prepare(x: np.ndarray, p: int, q: int) -> Stretches:
    """The demeaned gap-free stretches of ``x`` long enough to fit on (with the mean removed)."""
    series = np.asarray(x, dtype=float).ravel()
    if np.any(np.isinf(series)):
        raise DataError("ARMA fit: the series contains infinite values")
    if p < 0 or q < 0 or p + q == 0:
        raise ValueError(f"ARMA order must have p, q >= 0 and p + q >= 1, got ({p}, {q})")
    needed = arma_samples_needed(p, q)
    stretches = Stretches.of(series, 4 * (LONG_AR_ORDER + p + q))
    if stretches.samples < needed:
        raise DataError(f"ARMA fit: {stretches.samples} samples without gaps are too few for ARMA({p}, {q})")
    return stretches


def _finish(ar, ma, stretches: Stretches, method: str, sigma2: float, loglik=None) -> ArmaFit:
    from scipy.signal import lfilter

    ar, ma = tuple(float(v) for v in ar), tuple(float(v) for v in ma)
    stationary = _roots_outside_unit_circle(np.r_[1.0, -np.asarray(ar)])
    invertible = _roots_outside_unit_circle(np.r_[1.0, np.asarray(ma)])
    samples = stretches.samples
    if loglik is None:
        if invertible:  # the exact ARMA residuals (skipping the start-up); else keep the regression's
            a_poly, m_poly = np.r_[1.0, -np.asarray(ar)], np.r_[1.0, np.asarray(ma)]
            h = LONG_AR_ORDER
            eps = [stretches.inside(g, lfilter(a_poly, m_poly, rows, axis=1)[:, h:], h)
                   for g, rows in enumerate(stretches.rows)]  # fmt: skip
            sigma2 = float(np.mean(np.square(eps[0] if len(eps) == 1 else np.concatenate(eps))))
        loglik = -0.5 * samples * (math.log(2 * math.pi * sigma2) + 1)
    aic, bic = _criteria(loglik, len(ar) + len(ma) + 1, samples)
    problems = [w for w, ok in (("not stationary", stationary), ("not invertible", invertible)) if not ok]
    message = f"ARMA({len(ar)}, {len(ma)}) by {method}: " + (
        " and ".join(problems) if problems else "stationary and invertible"
    )
    return ArmaFit(ar, ma, float(sigma2), method, (len(ar), len(ma)), aic, bic, stationary, invertible,
                   message, stretches.mean)  # fmt: skip


def fit_ls(x: np.ndarray, p: int = 2, q: int = 1) -> ArmaFit:
    """The paper's two-stage least squares (Eq. 14-18), without fallback.

    Stage 1 fits an AR(:data:`LONG_AR_ORDER`) model by least squares; its residuals stand in for eps.
    Stage 2 regresses x_t on x_{t-1..t-p} and eps_{t-1..t-q}. ``sigma2`` is the variance of the fitted
    model's own residuals. Both stages solve their normal equations, built from sums of lagged
    products (the same estimates as a QR least squares, to ~1e-10; tested), without BLAS: 90,000
    samples take ~15 ms (tests/benchmarks/bench_arma.py).

    Parameters
    ----------
    x : (N,) array_like
        The series (e.g. VG1's output in deg/s).
    p, q : int
        The order.
    """
    return _fit_ls(_prepare(bounded_sample(x), p, q), p, q)


def _fit_ls(stretches: Stretches, p: int, q: int) -> ArmaFit:
    """:func:`fit_ls` on the demeaned gap-free ``stretches`` (all of a group's at once)."""
    h = LONG_AR_ORDER
    a_long = np.r_[1.0, -_long_ar(stretches, h)]
    start = h + max(p, q)
    targets: list[np.ndarray] = []
    columns: list[list[np.ndarray]] = [[] for _ in range(p + q)]
    for g, rows in enumerate(stretches.rows):
        width = rows.shape[1]
        eps = _long_ar_residuals(a_long, rows)
        eps[:, :h] = 0.0  # no residual before the long AR model has its h past values
        targets.append(stretches.inside(g, rows[:, start:], start))
        for j in range(1, p + 1):
            columns[j - 1].append(stretches.inside(g, rows[:, start - j : width - j], start))
        for j in range(1, q + 1):
            columns[p + j - 1].append(stretches.inside(g, eps[:, start - j : width - j], start))
    join = (lambda parts: parts[0]) if len(targets) == 1 else np.concatenate
    theta, regression_sigma2 = _regression(join(targets), [join(c) for c in columns])
    return _finish(theta[:p], theta[p:], stretches, "ls", sigma2=regression_sigma2)


def _long_ar_residuals(a_long: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``lfilter(a_long, [1], row)`` of every row (S, L) in one call: the rows joined with ``h`` zeros
    after each (h = len(a_long) - 1), so that an output h or more samples into its row sums that row's
    values only, exactly as the row alone gives it (its first h outputs are not used)."""
    from scipy.signal import lfilter

    count, width = rows.shape
    joined = np.zeros((count, width + a_long.size - 1))
    joined[:, :width] = rows
    return lfilter(a_long, [1.0], joined.ravel()).reshape(joined.shape)[:, :width]


def reflect_roots(polynomial: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``polynomial`` (coefficients of L^0, L^1, ..., L^0's = 1) with every root on or inside the unit
    circle replaced by 1 / conj(root); returns the new polynomial (L^0's = 1) and the moduli of the
    roots that were moved (empty: none). A root on the unit circle stays on it."""
    polynomial = np.asarray(polynomial, dtype=float)
    if len(polynomial) < 2 or not np.any(polynomial[1:]):
        return polynomial, np.empty(0)
    roots = np.roots(polynomial[::-1])
    inside = np.abs(roots) <= 1.0 + 1e-12
    if not inside.any():
        return polynomial, np.empty(0)
    moved = np.where(inside, 1.0 / np.conj(roots), roots)
    # prod(L - root) up to scale: real, since the roots come in conjugate pairs and reflection keeps them so
    reflected = np.real(np.poly(moved))[::-1]
    return reflected / reflected[0], np.abs(roots[inside])


#: significance of the likelihood-ratio test that accepts a reflected least-squares fit
REFLECTION_SIGNIFICANCE = 0.05


def _reflected_fit(fit: ArmaFit, stretches: Stretches) -> tuple[ArmaFit | None, bool]:
    """The LS ``fit`` with its inadmissible AR and MA roots reflected (see the module docstring), and
    whether the likelihood-ratio test accepts it; (None, False) when a root lies on the unit circle."""
    from scipy.stats import chi2

    ar_poly, ar_moved = reflect_roots(fit.ar_polynomial)
    ma_poly, ma_moved = reflect_roots(fit.ma_polynomial)
    reflected = _finish(-ar_poly[1:], ma_poly[1:], stretches, "ls", fit.sigma2)
    if not (reflected.stationary and reflected.invertible):
        return None, False
    residuals = stretches.residual_count(LONG_AR_ORDER)
    statistic = residuals * math.log(reflected.sigma2 / fit.sigma2)
    limit = float(chi2.ppf(1.0 - REFLECTION_SIGNIFICANCE, ar_moved.size + ma_moved.size))
    accepted = statistic <= limit
    moduli = ", ".join(
        f"{what} root |z| = {m:.7g} -> {1 / m:.7g}"
        for what, values in (("AR", ar_moved), ("MA", ma_moved))
        for m in values
    )
    verdict = "kept" if accepted else "rejected"
    note = (
        f"{fit.message}; reflected outside the unit circle ({moduli}): likelihood ratio "
        f"{statistic:.3g} {'<=' if accepted else '>'} {limit:.3g} (chi-square "
        f"{1 - REFLECTION_SIGNIFICANCE:.0%}), {verdict} ({reflected.message})"
    )
    return replace(reflected, message=note), accepted


def fit_mle(
    x: np.ndarray,
    p: int = 2,
    q: int = 1,
    progress: ProgressCallback | None = None,
    max_samples: int | None = None,
    start_from: ArmaFit | None = None,
) -> ArmaFit:
    """Exact maximum likelihood (:mod:`~vgyro_gui.core.fusion.arma_likelihood`: stationary, invertible by
    design), on at most ``max_samples`` (default :data:`MLE_MAX_SAMPLES`) from the middle of ``x`` (NaN:
    missing, predicted over).

    ``progress`` gets the fraction of (p + q) x :data:`MLE_EVALUATIONS_PER_COEFFICIENT` likelihood
    evaluations done after each (each is one Kalman filter pass over the sample); raising ``Cancelled``
    from it stops the fit.
    ``start_from``: a stationary, invertible fit of the same order to start the optimizer from (default:
    the least-squares fit of the sample, its inadmissible roots reflected; zeros where a root lies on
    the unit circle)."""
    limit = MLE_MAX_SAMPLES if max_samples is None else max_samples
    series = np.asarray(x, dtype=float).ravel()
    if series.size > limit:
        start = (series.size - limit) // 2
        series = series[start : start + limit]
    stretches = _prepare(series, p, q)
    unit = _likelihood_unit(series)
    start_ar, start_ma = (
        _start_values(stretches, p, q) if start_from is None else (start_from.ar, start_from.ma)
    )
    evaluations = [0]
    expected = max(1, p + q) * MLE_EVALUATIONS_PER_COEFFICIENT

    def counted() -> None:
        evaluations[0] += 1
        report(progress, min(0.99, evaluations[0] / expected))

    report(progress, 0.0)
    found = maximum_likelihood(
        (series - stretches.mean) / unit,
        np.asarray(start_ar),
        np.asarray(start_ma),
        MLE_MAX_ITERATIONS,
        counted,
    )
    report(progress, 1.0)
    sigma2 = found.sigma2 * unit**2  # concentrated out of the likelihood: its optimum given the rest
    # the density of x = unit * z is the density of z over unit, at each of the observed samples
    loglik = found.loglik - int(np.count_nonzero(np.isfinite(series))) * math.log(unit)
    return _finish(found.ar, found.ma, stretches, "mle", sigma2, loglik)


def _start_values(stretches: Stretches, p: int, q: int) -> tuple[np.ndarray, np.ndarray]:
    """Where the maximum-likelihood fit starts: the least-squares fit, its roots inside the unit circle
    reflected (:func:`reflect_roots`); zero coefficients for a polynomial with a root on the circle."""
    fit = _fit_ls(stretches, p, q)
    ar_poly, _ = reflect_roots(fit.ar_polynomial)
    ma_poly, _ = reflect_roots(fit.ma_polynomial)
    ar = -ar_poly[1:] if _roots_outside_unit_circle(ar_poly) else np.zeros(p)
    ma = ma_poly[1:] if _roots_outside_unit_circle(ma_poly) else np.zeros(q)
    return ar, ma


def _likelihood_unit(series: np.ndarray) -> float:
    """The scale the maximum-likelihood fit divides the series by, so that it is of order one: its
    standard deviation (in the data's units).

    Why (found with statsmodels' filter, which this fit used until round 13): it treated its covariance as
    converged when it changed by less than an absolute 1e-19 per step; with innovations of ~1e-10
    (deg/s)^2, VG1's at 100 Hz, that held from the first steps, so the likelihood it maximised was not
    the model's (on an 8 h record the fit stopped 308 log-likelihood units below the optimum, after 345
    evaluations). Scaled, the optimizer's finite-difference steps and tolerances are of the data's order
    whatever its units."""
    spread = float(np.nanstd(series))
    return spread if spread > 0 else 1.0


def fit_arma(
    x: np.ndarray,
    order: tuple[int, int] = (2, 1),
    method: str = "ls",
    progress: ProgressCallback | None = None,
) -> ArmaFit:
    """Fit ARMA(p, q) with ``method`` "ls" or "mle"; an LS fit that is not stationary or not invertible
    has its roots reflected, and falls back to MLE when that fits significantly worse (see the module).
    ``progress``: the maximum-likelihood fit's progress (see :func:`fit_mle`)."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    p, q = order
    if method == "mle":
        return fit_mle(x, p, q, progress)
    stretches = _prepare(bounded_sample(x), p, q)
    fit = _fit_ls(stretches, p, q)
    if fit.stationary and fit.invertible:
        return fit
    reflected, accepted = _reflected_fit(fit, stretches)
    if accepted and reflected is not None:  # (accepted implies a reflected fit)
        return reflected
    fallback = fit_mle(x, p, q, progress, MLE_FALLBACK_SAMPLES, start_from=reflected)
    tried = fit.message if reflected is None else reflected.message
    note = f"{tried}, so the maximum-likelihood fit is used instead ({fallback.message})"
    return replace(fallback, message=note)


def select_order(
    x: np.ndarray, method: str = "ls", criterion: str = "bic", max_p: int = 3, max_q: int = 2
) -> tuple[ArmaFit, dict[tuple[int, int], float]]:
    """Fit every order p <= max_p, q <= max_q (p + q >= 1) and return the best by AIC or BIC.

    Only stationary, invertible fits compete. Returns the best fit and the criterion of every order.
    """
    if criterion not in ("aic", "bic"):
        raise ValueError(f"criterion must be 'aic' or 'bic', got {criterion!r}")
    fits = [fit_arma(x, (p, q), method) for p in range(max_p + 1) for q in range(max_q + 1) if p + q]
    scores = {fit.order: getattr(fit, criterion) for fit in fits}
    usable = [fit for fit in fits if fit.stationary and fit.invertible]
    if not usable:
        raise DataError("ARMA order selection: no order gives a stationary, invertible model")
    return min(usable, key=lambda fit: getattr(fit, criterion)), scores
