"""The virtual-gyroscope pipeline (the paper's Sections 2 to 5) and its metrics.

static data -> detrend of the data to fuse (the paper's cubic, order selectable) -> noise terms of each
gyro (the noise-term analysis, by default on the data *not* detrended, so that K is not cut away) ->
VG1 (:func:`~vgyro_gui.core.fusion.models.conventional_model`) -> ARMA model of VG1's output -> VG2
(:func:`~vgyro_gui.core.fusion.models.arma_model`) -> metrics: the 1-sigma of each gyro, of the plain mean, of
VG1 and of VG2 after a warm-up, the ratio VG1/VG2, the Allan deviation of each output, and the dynamic
check of :mod:`vgyro_gui.core.fusion.dynamic`. Choices and their measured effect: ``docs/fusion.md``.

A caller may give the noise terms and the correlation (e.g. edited by a user), choose the ARMA order by
AIC/BIC, and watch the outputs while the filters run (``on_partial``): the Fusion tab runs exactly this.
The noise terms' helpers live in :mod:`vgyro_gui.core.fusion.terms` and are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation
from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.fusion.arma import ArmaFit, arma_samples_needed, fit_arma, select_order
from vgyro_gui.core.fusion.dynamic import DynamicCheck, dynamic_check
from vgyro_gui.core.fusion.models import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)
from vgyro_gui.core.fusion.terms import (
    GyroTermsUsed,
    checked_terms,
    default_names,
    default_omega_std,
    estimate_terms,
    resolve_terms,
)
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel, StreamingFilter
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.core.preprocess import detrend
from vgyro_gui.core.progress import ProgressCallback, report, scaled
from vgyro_gui.errors import DataError

__all__ = [
    "ARMA_SELECTIONS",
    "MIN_PARTIAL_BLOCK",
    "MIN_SAMPLES",
    "PARTIALS_PER_FILTER",
    "FusionOptions",
    "FusionResult",
    "GyroTermsUsed",
    "PartialCallback",
    "PartialFusion",
    "default_omega_std",
    "estimate_terms",
    "fuse",
    "partial_blocks",
    "resolve_terms",
]

#: fewest samples the pipeline accepts with the default options: the ARMA(2, 1) fit of VG1 needs
#: 10 (LONG_AR_ORDER + p + q) = 230 samples after the 10 % warm-up, so 256 in all (see samples_needed)
MIN_SAMPLES = 256
#: the largest order ``arma_selection`` "aic" / "bic" tries (select_order's max_p, max_q)
SELECTION_MAX_ORDER = (3, 2)
#: the filters run in about this many blocks (``on_partial`` is called after each)
PARTIALS_PER_FILTER = 16
#: smallest block of the stream, samples (fewer partials on short records)
MIN_PARTIAL_BLOCK = 2_000
#: values of ``FusionOptions.arma_selection``
ARMA_SELECTIONS = ("fixed", "aic", "bic")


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
    arma_selection : ``"fixed"`` (default: ``arma_order``), or ``"aic"`` / ``"bic"``: the best order by
        that criterion over p <= 3, q <= 2 (:func:`~vgyro_gui.core.fusion.arma.select_order`).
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
    arma_selection: str = "fixed"
    omega_std: float | None = None
    warmup_fraction: float = 0.1
    quantization_in_r: bool = True
    dynamic: bool = True


@dataclass(frozen=True, eq=False)
class PartialFusion:
    """The outputs so far, handed to ``fuse(..., on_partial=...)`` while a filter runs. Rates in deg/s.

    Attributes
    ----------
    stage : ``"vg1"`` or ``"vg2"``, the filter running.
    fused : (N, n) the detrended data being fused (the very array of the result's ``fused``).
    vg1 : (k,) VG1's omega state for the first k samples (all N once VG1 is done).
    vg2 : (k,) VG2's omega state for the first k samples, ``None`` while VG1 runs.
    warmup_samples, rate_hz : as in :class:`FusionResult`.

    ``vg1`` and ``vg2`` are read-only views of the run's buffers; their values do not change later.
    """

    stage: str
    fused: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray | None
    warmup_samples: int
    rate_hz: float


PartialCallback = Callable[[PartialFusion], None]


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
    arma_selection : how its order was chosen (``FusionOptions.arma_selection``); ``arma_scores``
        maps each (p, q) tried by automatic selection to its AIC or BIC (empty when fixed).
    omega_std : per-step std of omega's random walk used, deg/s; ``omega_std_source`` says why.
    quantization_in_r : whether R holds the identified quantization variances.
    terms : the coefficients used per gyro; ``correlation`` the n x n rho, ``correlation_given``
        whether it was given to :func:`fuse` (else computed from the data).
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
    arma_selection: str
    arma_scores: dict[tuple[int, int], float]
    omega_std: float
    omega_std_source: str
    quantization_in_r: bool
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray
    correlation_given: bool
    vg1_model: LinearGaussianModel
    vg2_model: LinearGaussianModel
    allan: dict[str, AllanResult]
    dynamic: DynamicCheck | None


def fuse(
    data: np.ndarray,
    rate_hz: float,
    names: Sequence[str] | None = None,
    options: FusionOptions = FusionOptions(),
    terms: Sequence[NoiseTerms | GyroTermsUsed] | None = None,
    progress: ProgressCallback | None = None,
    *,
    correlation: np.ndarray | None = None,
    on_partial: PartialCallback | None = None,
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
    terms : sequence of NoiseTerms or GyroTermsUsed, optional
        Noise terms per gyro: :class:`NoiseTerms` (e.g. from a saved ``vgyro analyze --json``) are
        resolved with the documented fallbacks (:func:`resolve_terms`); :class:`GyroTermsUsed` (e.g.
        edited by the user) are used as given. Estimated from ``data`` when omitted.
    progress : callable, optional
        Called with the fraction done; raise ``Cancelled`` from it to stop.
    correlation : (n, n) array_like, optional
        The correlation matrix rho to build Q' and R from, instead of the one computed from the data
        (symmetric, unit diagonal, positive semi-definite).
    on_partial : callable, optional
        Called from the calling thread with a :class:`PartialFusion` after each block of each filter
        (:func:`partial_blocks`: about :data:`PARTIALS_PER_FILTER`), so that a caller can show the
        outputs while the filters run. It changes none of the numbers (see :func:`_omega`).

    Returns
    -------
    FusionResult

    Raises
    ------
    DataError
        Data, options, terms or correlation the pipeline cannot use (the message names the gyro or
        the parameter).
    """
    data, names = _checked(data, rate_hz, names, options)
    period = 1.0 / float(rate_hz)
    samples, n = data.shape
    report(progress, 0.0)
    if terms is None:
        terms = estimate_terms(data, rate_hz, options.noise_detrend_order, scaled(progress, 0.0, 0.1), names)
    used = checked_terms(names, terms)
    report(progress, 0.1)
    fused = detrend(data, options.detrend_order) if options.detrend_order is not None else data.copy()
    if correlation is None:
        rho = correlation_matrix(data, detrend_order=options.detrend_order)
    else:
        rho = _checked_correlation(correlation, n)
    q_prime = rrw_covariance([t.K_deg_h15 for t in used], rho, period)
    quant = [t.Q_deg or 0.0 for t in used] if options.quantization_in_r else None
    r = arw_covariance([t.N_deg_rh for t in used], rho, period, quant)
    if options.omega_std is None:
        omega_std, omega_source = default_omega_std(used, period), "K_min sqrt(T) (default)"
    else:
        omega_std, omega_source = float(options.omega_std), "given"
    omega_var = omega_var_from_std(omega_std, period)
    warmup = int(options.warmup_fraction * samples)

    def watcher(stage: str) -> Callable[[np.ndarray], None] | None:
        """What ``_omega`` calls after each block of ``stage``: ``on_partial`` with the outputs so far."""
        if on_partial is None:
            return None

        def watch(so_far: np.ndarray) -> None:
            vg1_so_far, vg2_so_far = (so_far, None) if stage == "vg1" else (_read_only(vg1), so_far)
            on_partial(PartialFusion(stage, fused, vg1_so_far, vg2_so_far, warmup, float(rate_hz)))

        return watch

    model1 = conventional_model(q_prime, r, omega_var, period)
    vg1 = _omega(model1, fused, scaled(progress, 0.1, 0.4), watcher("vg1"))
    arma, arma_scores = _fit_arma(vg1[warmup:], options)
    model2 = arma_model(q_prime, r, omega_var, period, arma.ar, arma.ma, arma.sigma2)
    vg2 = _omega(model2, fused, scaled(progress, 0.4, 0.7), watcher("vg2"))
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
        arma_selection=options.arma_selection,
        arma_scores=arma_scores,
        omega_std=omega_std,
        omega_std_source=omega_source,
        quantization_in_r=options.quantization_in_r,
        terms=used,
        correlation=rho,
        correlation_given=correlation is not None,
        vg1_model=model1,
        vg2_model=model2,
        allan=allan,
        dynamic=dynamic,
    )


def _omega(
    model: LinearGaussianModel,
    z: np.ndarray,
    progress: ProgressCallback | None,
    on_block: Callable[[np.ndarray], None] | None,
) -> np.ndarray:
    """Omega (the last state) of ``model`` filtered over ``z``, block by block.

    A :class:`~vgyro_gui.core.kalman.filter.StreamingFilter` is fed :func:`partial_blocks` of ``z`` in turn
    (its state carried from one to the next); ``on_block``, if given, gets the outputs so far (a
    read-only view) after each. The blocks do not depend on ``on_block``, so watching a run changes
    none of its numbers. Against a single :func:`~vgyro_gui.core.kalman.filter.run_filter` call the split
    changes only the batch engine's rounding (measured: 2e-13 to 2e-12 of the output's amplitude on
    6,000 samples, 5e-12 on 90,000; tests/core/test_fusion.py).
    """
    total = z.shape[0]
    out = np.empty(total)
    stream = StreamingFilter(model)
    report(progress, 0.0)
    for start, stop in partial_blocks(total):
        out[start:stop] = stream.update(z[start:stop])[:, -1]
        if on_block is not None:
            on_block(_read_only(out[:stop]))
        report(progress, stop / total)
    return out


def partial_blocks(samples: int) -> list[tuple[int, int]]:
    """The (start, stop) blocks :func:`fuse` filters ``samples`` in: about :data:`PARTIALS_PER_FILTER`
    of them, none shorter than :data:`MIN_PARTIAL_BLOCK` (but the last) nor longer than the batch
    engine's :data:`~vgyro_gui.core.kalman.filter.SEGMENT` (which bounds its memory)."""
    block = min(SEGMENT, max(MIN_PARTIAL_BLOCK, -(-samples // PARTIALS_PER_FILTER)))
    return [(start, min(samples, start + block)) for start in range(0, samples, block)]


def _read_only(x: np.ndarray) -> np.ndarray:
    view = x.view()
    view.flags.writeable = False
    return view


def _fit_arma(x: np.ndarray, options: FusionOptions) -> tuple[ArmaFit, dict[tuple[int, int], float]]:
    """The ARMA model of VG1's output: the fixed order, or the best order by AIC/BIC with every score."""
    if options.arma_selection == "fixed":
        return fit_arma(x, order=options.arma_order, method=options.arma_method), {}
    return select_order(x, method=options.arma_method, criterion=options.arma_selection)


def _largest_order(options: FusionOptions) -> tuple[int, int]:
    """The largest ARMA order the options fit: the fixed one, or the largest one selection tries."""
    return options.arma_order if options.arma_selection == "fixed" else SELECTION_MAX_ORDER


def samples_needed(options: FusionOptions) -> int:
    """Fewest samples :func:`fuse` accepts with ``options``: enough that the ARMA fit of VG1 after the
    warm-up gets the :func:`~vgyro_gui.core.fusion.arma.arma_samples_needed` of its largest order."""
    arma = arma_samples_needed(*_largest_order(options))
    fraction = min(max(options.warmup_fraction, 0.0), 0.9)
    samples = math.ceil(arma / (1.0 - fraction))
    while samples - int(fraction * samples) < arma:
        samples += 1
    return samples


def _checked_correlation(rho: np.ndarray, n: int) -> np.ndarray:
    m = np.array(rho, dtype=float)
    if m.shape != (n, n):
        raise DataError(f"the correlation matrix must be {n} x {n}, got {m.shape}")
    if not np.all(np.isfinite(m)) or not np.allclose(m, m.T) or not np.allclose(np.diag(m), 1.0):
        raise DataError("the correlation matrix must be symmetric with a unit diagonal")
    if np.any(np.abs(m) > 1.0):
        raise DataError("correlation coefficients must lie in [-1, 1]")
    if np.min(np.linalg.eigvalsh(m)) < -1e-12:
        raise DataError("the correlation matrix is not positive semi-definite: no gyro array has it")
    return m


def _checked(
    data: np.ndarray, rate_hz: float, names: Sequence[str] | None, options: FusionOptions
) -> tuple[np.ndarray, list[str]]:
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] < 2:
        raise DataError(f"fusion needs at least 2 gyros, got data of shape {data.shape}")
    needed = samples_needed(options)
    if data.shape[0] < needed:
        raise DataError(
            f"fusion needs at least {needed} samples, got {data.shape[0]} (the ARMA fit of VG1 needs "
            f"{arma_samples_needed(*_largest_order(options))} after the "
            f"{options.warmup_fraction:.0%} warm-up)"
        )
    if not np.all(np.isfinite(data)):
        raise DataError("the data to fuse contain NaN or infinite values")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise DataError(f"the sample rate must be > 0 Hz, got {rate_hz}")
    if not 0.0 <= options.warmup_fraction < 0.9:
        raise DataError(f"the warm-up fraction must be in [0, 0.9), got {options.warmup_fraction}")
    if options.omega_std is not None and not (np.isfinite(options.omega_std) and options.omega_std > 0):
        raise DataError(f"omega std must be > 0 deg/s, got {options.omega_std}")
    if options.arma_selection not in ARMA_SELECTIONS:
        raise DataError(
            f"the ARMA order selection must be one of {ARMA_SELECTIONS}, got {options.arma_selection!r}"
        )
    names = list(names) if names is not None else default_names(data.shape[1])
    if len(names) != data.shape[1]:
        raise DataError(f"{len(names)} names for {data.shape[1]} gyros")
    return data, names
