"""The Fusion tab's computation: the core's virtual-gyroscope pipeline, run so that partial outputs stream.

:func:`~vgyro_gui.core.fusion_pipeline.fuse` runs each Kalman filter in one call and takes the
correlation from the data. The tab needs two things it does not offer: the filtered outputs *while*
the filters run (so the plots fill as they go), and a correlation matrix edited by the user. So this
module runs the same steps with the core's building blocks (the same models, ARMA fit, metrics,
Allan deviation and dynamic check), filtering through :class:`~vgyro_gui.core.kalman.StreamingFilter`
block by block and handing each block's progress to ``on_partial``. The numbers equal ``fuse()``'s
for the same inputs to rounding (the block split changes the last bits, ~1e-14 relative); the tests
check this. No Qt here: the GUI runs :func:`fuse_streamed` in a worker and relays the partials.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan import allan_deviation
from vgyro_gui.core.arma import ArmaFit, fit_arma, select_order
from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.fusion import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)
from vgyro_gui.core.fusion_dynamic import dynamic_check
from vgyro_gui.core.fusion_pipeline import (
    MIN_SAMPLES,
    FusionOptions,
    FusionResult,
    GyroTermsUsed,
    default_omega_std,
)
from vgyro_gui.core.fusion_sim import TURNTABLE_SEGMENT_S, TURNTABLE_SEGMENTS, turntable_profile
from vgyro_gui.core.kalman import LinearGaussianModel, StreamingFilter
from vgyro_gui.core.preprocess import detrend
from vgyro_gui.core.progress import ProgressCallback, report, scaled
from vgyro_gui.errors import DataError

#: partial results per filter run (the plots redraw this many times per filter, at most)
PARTIALS_PER_FILTER = 16
#: smallest block handed to the streaming filter, samples
MIN_BLOCK = 2_000
#: ARMA order selection: "fixed" uses ``FusionOptions.arma_order``, else the criterion's best order
ARMA_SELECTIONS = ("fixed", "aic", "bic")


@dataclass(frozen=True)
class FusionInputs:
    """What one run fuses, as chosen in the parameter panel.

    Attributes
    ----------
    data : (N, n) raw static rates, deg/s (already cut to the sample count).
    rate_hz : sample rate, Hz.
    names : gyro names.
    terms : N, K, Q per gyro (from the Allan tab or estimated, possibly edited).
    correlation : (n, n) rho to use, or ``None`` to compute it as ``fuse()`` does.
    options : the core's settings (detrend, ARMA order and method, omega std, warm-up, dynamic).
    arma_selection : one of :data:`ARMA_SELECTIONS`.
    """

    data: np.ndarray
    rate_hz: float
    names: tuple[str, ...]
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray | None
    options: FusionOptions
    arma_selection: str = "fixed"


@dataclass(frozen=True, eq=False)
class PartialFusion:
    """Outputs so far, for the plots. Arrays are read-only views of the worker's buffers.

    ``stage`` is "vg1" or "vg2"; ``vg1`` holds the filtered samples so far (all of them once VG1 is
    done), ``vg2`` likewise or ``None`` before VG2 starts.
    """

    stage: str
    fused: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray | None
    warmup_samples: int
    rate_hz: float


@dataclass(frozen=True, eq=False)
class DynamicTrace:
    """The first turntable cycle after the warm-up, for the dynamic plot. Rates in deg/s, t in s."""

    t: np.ndarray
    truth: np.ndarray
    mean: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray


@dataclass(frozen=True, eq=False)
class TabFusion:
    """A finished run: the core's :class:`FusionResult` plus what the tab shows beyond it.

    ``arma_scores`` maps each (p, q) tried by automatic selection to its AIC/BIC (empty when fixed);
    ``correlation_edited`` tells whether rho came from the user; ``trace`` is the dynamic plot's data.
    """

    result: FusionResult
    arma_selection: str
    arma_scores: dict[tuple[int, int], float]
    correlation_edited: bool
    trace: DynamicTrace | None


PartialCallback = Callable[[PartialFusion], None]


def fuse_streamed(
    inputs: FusionInputs, progress: ProgressCallback | None = None, on_partial: PartialCallback | None = None
) -> TabFusion:
    """Run VG1, the ARMA fit and VG2 on ``inputs`` and compute the paper's metrics.

    Parameters
    ----------
    inputs : FusionInputs
        Data and parameters.
    progress : callable, optional
        Fraction done; raise ``Cancelled`` from it to stop.
    on_partial : callable, optional
        Called with a :class:`PartialFusion` after each filtered block (from the calling thread).

    Raises
    ------
    DataError
        Too few samples, or parameters the filters cannot use (e.g. a correlation that is not a
        correlation matrix).
    """
    data, opts, rate_hz = np.asarray(inputs.data, dtype=float), inputs.options, float(inputs.rate_hz)
    samples, n = data.shape
    if samples < MIN_SAMPLES:
        raise DataError(f"fusion needs at least {MIN_SAMPLES} samples, got {samples}")
    if len(inputs.terms) != n or len(inputs.names) != n:
        raise DataError(f"noise terms for {len(inputs.terms)} gyros given, but the data have {n}")
    period = 1.0 / rate_hz
    report(progress, 0.0)
    fused = detrend(data, opts.detrend_order) if opts.detrend_order is not None else data.copy()
    edited = inputs.correlation is not None
    rho = (
        _checked_correlation(inputs.correlation, n)
        if edited
        else correlation_matrix(data, opts.detrend_order)
    )
    terms = inputs.terms
    q_prime = rrw_covariance([t.K_deg_h15 for t in terms], rho, period)
    quant = [t.Q_deg or 0.0 for t in terms] if opts.quantization_in_r else None
    r = arw_covariance([t.N_deg_rh for t in terms], rho, period, quant)
    if opts.omega_std is None:
        omega_std, omega_source = default_omega_std(terms, period), "K_min sqrt(T) (default)"
    else:
        omega_std, omega_source = float(opts.omega_std), "given"
    omega_var = omega_var_from_std(omega_std, period)
    warmup = int(opts.warmup_fraction * samples)

    def partial(stage: str, vg1: np.ndarray, vg2: np.ndarray | None) -> None:
        if on_partial is not None:
            on_partial(PartialFusion(stage, fused, vg1, vg2, warmup, rate_hz))

    model1 = conventional_model(q_prime, r, omega_var, period)
    vg1 = _stream(model1, fused, scaled(progress, 0.05, 0.35), lambda x: partial("vg1", x, None))
    arma, scores = _fit_arma(vg1[warmup:], opts, inputs.arma_selection)
    report(progress, 0.45)
    model2 = arma_model(q_prime, r, omega_var, period, arma.ar, arma.ma, arma.sigma2)
    vg2 = _stream(model2, fused, scaled(progress, 0.45, 0.75), lambda x: partial("vg2", vg1, x))
    mean = fused.mean(axis=1)

    def std(x: np.ndarray) -> float:
        return float(np.std(x[warmup:]))

    names = tuple(inputs.names)
    outputs = {**{name: fused[:, i] for i, name in enumerate(names)}, "mean": mean, "vg1": vg1, "vg2": vg2}
    allan = {key: allan_deviation(x, rate_hz, confidence=False) for key, x in outputs.items()}
    report(progress, 0.8)
    dynamic = trace = None
    if opts.dynamic:
        dynamic = dynamic_check(fused, rate_hz, names, model1, model2, warmup, scaled(progress, 0.8, 0.95))
        trace = dynamic_trace(fused, rate_hz, model1, model2, warmup)
    report(progress, 1.0)
    result = FusionResult(
        names=names,
        rate_hz=rate_hz,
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
        quantization_in_r=opts.quantization_in_r,
        terms=terms,
        correlation=rho,
        vg1_model=model1,
        vg2_model=model2,
        allan=allan,
        dynamic=dynamic,
    )
    return TabFusion(result, inputs.arma_selection, scores, edited, trace)


def dynamic_trace(
    fused: np.ndarray, rate_hz: float, model1: LinearGaussianModel, model2: LinearGaussianModel, warmup: int
) -> DynamicTrace:
    """The first turntable cycle after the warm-up through both filters (the same inputs as the core's
    :func:`~vgyro_gui.core.fusion_dynamic.dynamic_check`, cut short for plotting)."""
    cycle = int(round(len(TURNTABLE_SEGMENTS) * TURNTABLE_SEGMENT_S * rate_hz))
    stop = min(fused.shape[0], warmup + cycle)
    truth = turntable_profile(stop, rate_hz)
    z = fused[:stop] + truth[:, None]
    vg1 = StreamingFilter(model1).update(z)[:, -1]
    vg2 = StreamingFilter(model2).update(z)[:, -1]
    t = np.arange(stop) / rate_hz
    keep = slice(warmup, stop)
    return DynamicTrace(t[keep], truth[keep], z[keep].mean(axis=1), vg1[keep], vg2[keep])


def _stream(
    model: LinearGaussianModel,
    z: np.ndarray,
    progress: ProgressCallback | None,
    on_block: Callable[[np.ndarray], None],
) -> np.ndarray:
    """Omega (the last state) of ``model`` over ``z``, filtered block by block; ``on_block`` gets the
    outputs so far after each block."""
    total = z.shape[0]
    out = np.empty(total)
    block = max(MIN_BLOCK, -(-total // PARTIALS_PER_FILTER))
    stream = StreamingFilter(model)
    for start in range(0, total, block):
        stop = min(total, start + block)
        out[start:stop] = stream.update(z[start:stop])[:, -1]
        view = out[:stop].view()
        view.flags.writeable = False
        on_block(view)
        report(progress, stop / total)
    return out


def _fit_arma(
    x: np.ndarray, opts: FusionOptions, selection: str
) -> tuple[ArmaFit, dict[tuple[int, int], float]]:
    if selection not in ARMA_SELECTIONS:
        raise ValueError(f"arma_selection must be one of {ARMA_SELECTIONS}, got {selection!r}")
    if selection == "fixed":
        return fit_arma(x, order=opts.arma_order, method=opts.arma_method), {}
    return select_order(x, method=opts.arma_method, criterion=selection)


def _checked_correlation(rho: np.ndarray, n: int) -> np.ndarray:
    m = np.asarray(rho, dtype=float)
    if m.shape != (n, n):
        raise DataError(f"the correlation matrix must be {n} x {n}, got {m.shape}")
    if not np.all(np.isfinite(m)) or not np.allclose(m, m.T) or not np.allclose(np.diag(m), 1.0):
        raise DataError("the correlation matrix must be symmetric with a unit diagonal")
    if np.any(np.abs(m) > 1.0):
        raise DataError("correlation coefficients must lie in [-1, 1]")
    if np.min(np.linalg.eigvalsh(m)) < -1e-12:
        raise DataError("the edited correlation matrix is not positive semi-definite: no gyro array has it")
    return m
