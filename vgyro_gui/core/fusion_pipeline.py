"""The virtual-gyroscope pipeline (the paper's Sections 2 to 5) and its metrics.

static data -> detrend of the data to fuse (the paper's cubic, order selectable) -> noise terms of each
gyro (the noise-term analysis, by default on the data *not* detrended, so that K is not cut away) ->
VG1 (:func:`~vgyro_gui.core.fusion.conventional_model`) -> ARMA model of VG1's output -> VG2
(:func:`~vgyro_gui.core.fusion.arma_model`) -> metrics: the 1-sigma of each gyro, of the plain mean, of
VG1 and of VG2 after a warm-up, the ratio VG1/VG2, the Allan deviation of each output, and the dynamic
check of :mod:`vgyro_gui.core.fusion_dynamic`. Choices and their measured effect: ``docs/fusion.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vgyro_gui.core.allan import AllanResult, allan_deviation
from vgyro_gui.core.analysis import AnalysisSettings, analyze_array
from vgyro_gui.core.arma import ArmaFit, fit_arma
from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.fusion import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)
from vgyro_gui.core.fusion_dynamic import DynamicCheck, dynamic_check
from vgyro_gui.core.kalman import LinearGaussianModel, run_filter
from vgyro_gui.core.noise_terms import Coefficient, NoiseTerms
from vgyro_gui.core.preprocess import detrend
from vgyro_gui.core.progress import ProgressCallback, report, scaled
from vgyro_gui.errors import DataError

#: fewest samples the pipeline accepts (the noise analysis needs 100; the warm-up and the ARMA fit more)
MIN_SAMPLES = 200


@dataclass(frozen=True)
class FusionOptions:
    """Settings of :func:`fuse`.

    Attributes
    ----------
    detrend_order : polynomial order removed from the data to fuse (the paper: 3); ``None`` keeps it.
    noise_detrend_order : order removed before the noise analysis; ``None`` (default) keeps the data
        as recorded, so that the rate random walk is not cut away.
    arma_order : (p, q) of the ARMA model of VG1's output (the paper: (2, 1)).
    arma_method : ``"ls"`` (the paper's two-stage least squares) or ``"mle"``.
    omega_std : per-step standard deviation of omega's random walk, deg/s; ``None`` (default): the
        rate random walk of the quietest gyro, K_min sqrt(T) (see :func:`default_omega_std`).
    warmup_fraction : leading fraction of the samples left out of the 1-sigma and RMS metrics.
    quantization_in_r : add each gyro's identified quantization variance 2 Q^2 / T^2 to R.
    dynamic : also run the dynamic check (a turntable profile through the same filters).
    """

    detrend_order: int | None = 3
    noise_detrend_order: int | None = None
    arma_order: tuple[int, int] = (2, 1)
    arma_method: str = "ls"
    omega_std: float | None = None
    warmup_fraction: float = 0.1
    quantization_in_r: bool = True
    dynamic: bool = True


@dataclass(frozen=True)
class GyroTermsUsed:
    """The coefficients one gyro's rows of Q' and R are built from, in their customary units.

    ``sources`` maps "N", "K", "Q" to how each value was obtained: "fit", "upper bound" (not
    identified: the 2-sigma upper bound is used), "not identified" (Q left out of R), "not available"
    (K: no value and no bound; 0 is used).
    """

    name: str
    N_deg_rh: float
    K_deg_h15: float
    Q_deg: float | None
    sources: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class FusionResult:
    """Everything :func:`fuse` computed. Rates in deg/s, 1-sigma after the warm-up.

    Attributes
    ----------
    names, rate_hz, samples, warmup_samples : the inputs and the warm-up length.
    fused : (N, n) the detrended data that were fused.
    mean, vg1, vg2 : (N,) the plain mean of the gyros, VG1's and VG2's omega state.
    single_std, mean_std, vg1_std, vg2_std, ratio : the paper's metrics; ratio = vg1_std / vg2_std.
    arma : the ARMA fit of VG1's output used by VG2.
    omega_std : per-step std of omega's random walk used, deg/s; ``omega_std_source`` says why.
    quantization_in_r : whether R holds the identified quantization variances.
    terms : the coefficients used per gyro; ``correlation`` the n x n rho.
    vg1_model, vg2_model : the two Kalman models.
    allan : Allan deviation (octave) of each output, keyed by gyro name, "mean", "vg1", "vg2".
    dynamic : the dynamic check, or ``None`` when not asked.
    """

    names: tuple[str, ...]
    rate_hz: float
    samples: int
    warmup_samples: int
    fused: np.ndarray
    mean: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray
    single_std: tuple[float, ...]
    mean_std: float
    vg1_std: float
    vg2_std: float
    ratio: float
    arma: ArmaFit
    omega_std: float
    omega_std_source: str
    quantization_in_r: bool
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray
    vg1_model: LinearGaussianModel
    vg2_model: LinearGaussianModel
    allan: dict[str, AllanResult]
    dynamic: DynamicCheck | None


def estimate_terms(
    data: np.ndarray,
    rate_hz: float,
    detrend_order: int | None = None,
    progress: ProgressCallback | None = None,
) -> tuple[NoiseTerms, ...]:
    """Each gyro's IEEE Std 952 terms from the noise-term analysis (its joint fit, as ``vgyro analyze``).

    ``detrend_order`` is the analysis's own setting: ``None`` (no detrend) by default.
    """
    names = [f"gyro{i + 1}" for i in range(np.shape(data)[1])]
    analysis = analyze_array(data, rate_hz, names, AnalysisSettings(detrend_order=detrend_order), progress)
    return tuple(g.joint.terms for g in analysis.gyros)


def resolve_terms(names: Sequence[str], terms: Sequence[NoiseTerms]) -> tuple[GyroTermsUsed, ...]:
    """Pick the value of N, K and Q for each gyro, with the documented fallbacks.

    N and K: the fitted value, else the 2-sigma upper bound; N must be one of these (a
    :class:`DataError` otherwise), K falls back to 0. Q: only an identified value enters R.
    """
    used = []
    for name, t in zip(names, terms):
        sources = {}
        n_value, sources["N"] = _value_or_bound(t.angle_random_walk)
        if n_value is None:
            raise DataError(f"{name}: the angle random walk N has neither a value nor an upper bound")
        k_value, sources["K"] = _value_or_bound(t.rate_random_walk)
        if k_value is None:
            k_value, sources["K"] = 0.0, "not available"
        q_value = t.quantization.value
        sources["Q"] = "fit" if q_value is not None else "not identified"
        used.append(GyroTermsUsed(name, float(n_value), float(k_value), q_value, sources))
    return tuple(used)


def default_omega_std(terms: Sequence[GyroTermsUsed], period: float) -> float:
    """K_min sqrt(T) in deg/s: omega may wander as fast as the quietest gyro's bias, no faster.

    The paper obtains sigma'^2 "by Allan variance" like the sigma_i^2 of Q'; on static data the true
    rate should drift no more than the best gyro's rate random walk, so that is the step given to omega.
    """
    k = min(t.K_deg_h15 for t in terms) / 3600.0**1.5
    return float(k * np.sqrt(period))


def fuse(
    data: np.ndarray,
    rate_hz: float,
    names: Sequence[str] | None = None,
    options: FusionOptions = FusionOptions(),
    terms: Sequence[NoiseTerms] | None = None,
    progress: ProgressCallback | None = None,
) -> FusionResult:
    """Run the whole virtual-gyroscope pipeline on static data.

    Parameters
    ----------
    data : (N, n) array_like
        Static rates in deg/s, n >= 2 gyros.
    rate_hz : float
        Sample rate in Hz.
    names : sequence of str, optional
        Gyro names (default gyro1 .. gyron).
    options : FusionOptions
        Settings; the defaults are the documented ones.
    terms : sequence of NoiseTerms, optional
        Noise terms per gyro (e.g. from a saved ``vgyro analyze --json``); estimated when omitted.
    progress : callable, optional
        Called with the fraction done; raise ``Cancelled`` from it to stop.

    Returns
    -------
    FusionResult
    """
    data, names = _checked(data, rate_hz, names, options)
    period = 1.0 / float(rate_hz)
    samples, n = data.shape
    report(progress, 0.0)
    if terms is None:
        terms = estimate_terms(data, rate_hz, options.noise_detrend_order, scaled(progress, 0.0, 0.1))
    if len(terms) != n:
        raise DataError(f"noise terms for {len(terms)} gyros given, but the data have {n}")
    used = resolve_terms(names, terms)
    report(progress, 0.1)
    fused = detrend(data, options.detrend_order) if options.detrend_order is not None else data.copy()
    rho = correlation_matrix(data, detrend_order=options.detrend_order)
    q_prime = rrw_covariance([t.K_deg_h15 for t in used], rho, period)
    quant = [t.Q_deg or 0.0 for t in used] if options.quantization_in_r else None
    r = arw_covariance([t.N_deg_rh for t in used], rho, period, quant)
    if options.omega_std is None:
        omega_std, omega_source = default_omega_std(used, period), "K_min sqrt(T) (default)"
    else:
        omega_std, omega_source = float(options.omega_std), "given"
    omega_var = omega_var_from_std(omega_std, period)
    warmup = int(options.warmup_fraction * samples)

    model1 = conventional_model(q_prime, r, omega_var, period)
    vg1 = run_filter(model1, fused, progress=scaled(progress, 0.1, 0.4)).x[:, -1]
    arma = fit_arma(vg1[warmup:], order=options.arma_order, method=options.arma_method)
    model2 = arma_model(q_prime, r, omega_var, period, arma.ar, arma.ma, arma.sigma2)
    vg2 = run_filter(model2, fused, progress=scaled(progress, 0.4, 0.7)).x[:, -1]
    mean = fused.mean(axis=1)

    def std(x: np.ndarray) -> float:
        return float(np.std(x[warmup:]))

    outputs = {**{name: fused[:, i] for i, name in enumerate(names)}, "mean": mean, "vg1": vg1, "vg2": vg2}
    allan = {key: allan_deviation(x, rate_hz, confidence=False) for key, x in outputs.items()}
    report(progress, 0.75)
    dynamic = None
    if options.dynamic:
        dynamic = dynamic_check(
            fused, rate_hz, names, model1, model2, warmup, progress=scaled(progress, 0.75, 1.0)
        )
    report(progress, 1.0)
    return FusionResult(
        names=tuple(names),
        rate_hz=float(rate_hz),
        samples=samples,
        warmup_samples=warmup,
        fused=fused,
        mean=mean,
        vg1=vg1,
        vg2=vg2,
        single_std=tuple(std(fused[:, i]) for i in range(n)),
        mean_std=std(mean),
        vg1_std=std(vg1),
        vg2_std=std(vg2),
        ratio=std(vg1) / std(vg2),
        arma=arma,
        omega_std=omega_std,
        omega_std_source=omega_source,
        quantization_in_r=options.quantization_in_r,
        terms=used,
        correlation=rho,
        vg1_model=model1,
        vg2_model=model2,
        allan=allan,
        dynamic=dynamic,
    )


def _value_or_bound(c: Coefficient) -> tuple[float | None, str]:
    if c.value is not None:
        return c.value, "fit"
    if c.upper_bound is not None:
        return c.upper_bound, "upper bound"
    return None, "not available"


def _checked(
    data: np.ndarray, rate_hz: float, names: Sequence[str] | None, options: FusionOptions
) -> tuple[np.ndarray, list[str]]:
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] < 2:
        raise DataError(f"fusion needs at least 2 gyros, got data of shape {data.shape}")
    if data.shape[0] < MIN_SAMPLES:
        raise DataError(f"fusion needs at least {MIN_SAMPLES} samples, got {data.shape[0]}")
    if not np.all(np.isfinite(data)):
        raise DataError("the data to fuse contain NaN or infinite values")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise DataError(f"the sample rate must be > 0 Hz, got {rate_hz}")
    if not 0.0 <= options.warmup_fraction < 0.9:
        raise DataError(f"the warm-up fraction must be in [0, 0.9), got {options.warmup_fraction}")
    if options.omega_std is not None and not (np.isfinite(options.omega_std) and options.omega_std > 0):
        raise DataError(f"omega std must be > 0 deg/s, got {options.omega_std}")
    names = list(names) if names is not None else [f"gyro{i + 1}" for i in range(data.shape[1])]
    if len(names) != data.shape[1]:
        raise DataError(f"{len(names)} names for {data.shape[1]} gyros")
    return data, names
