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
from dataclasses import replace

import numpy as np

from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.fusion.arma import ArmaFit, arma_samples_needed, fit_arma, select_order
from vgyro_gui.core.fusion.bandwidth import check_bandwidth, omega_std_for_bandwidth
from vgyro_gui.core.fusion.channels import KalmanChannel
from vgyro_gui.core.fusion.comparison_job import ComparisonJob, run_comparison_job
from vgyro_gui.core.fusion.dynamic import DYNAMIC_MAX_SAMPLES, dynamic_check
from vgyro_gui.core.fusion.metrics import output_metrics
from vgyro_gui.core.fusion.models import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)
from vgyro_gui.core.fusion.options import (
    ARMA_SELECTIONS,
    MIN_PARTIAL_BLOCK,
    MIN_SAMPLES,
    PARTIALS_PER_FILTER,
    SELECTION_MAX_ORDER,
    FusionOptions,
    FusionResult,
    PartialCallback,
    PartialFusion,
)
from vgyro_gui.core.fusion.terms import (
    GyroTermsUsed,
    checked_terms,
    default_names,
    default_omega_std,
    estimate_terms,
    resolve_terms,
    terms_analysis,
)
from vgyro_gui.core.fusion.tradeoff import tradeoff_sweep
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel
from vgyro_gui.core.kalman.response import filter_bandwidth_hz
from vgyro_gui.core.kalman.smoother import rts_smooth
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
    "fusion_correlation",
    "partial_blocks",
    "resolve_terms",
]

#: the most gyros fused in one run: the Kalman filter's state and covariance grow with them and its
#: work as their cube (3,000 samples, measured on 2 loaded cores: 16 gyros 41 s, 64 over 300 s)
MAX_FUSED_GYROS = 32
#: the stages' shares of the progress bar: noise terms, VG1, ARMA, VG2, the further outputs with every
#: output's metrics, (the dynamic check to the end)
_STAGES = (0.1, 0.3, 0.35, 0.5, 0.8)
#: the output sink of :func:`fuse`: ``on_rows(start, columns)`` with the block's columns by name
RowsCallback = Callable[[int, dict[str, np.ndarray]], None]


def fuse(
    data: np.ndarray,
    rate_hz: float,
    names: Sequence[str] | None = None,
    options: FusionOptions = FusionOptions(),  # noqa: B008 - frozen, immutable
    terms: Sequence[NoiseTerms | GyroTermsUsed] | None = None,
    progress: ProgressCallback | None = None,
    *,
    correlation: np.ndarray | None = None,
    computed_correlation: np.ndarray | None = None,
    on_partial: PartialCallback | None = None,
    on_rows: RowsCallback | None = None,
) -> FusionResult:
    """Run the whole virtual-gyroscope pipeline on static data.

    Parameters
    ----------
    data : (N, n) array_like
        Static rates in deg/s, n >= 2 gyros, on a regular grid; NaN where a sample is missing (a row of
        NaN: no gyro measured; a NaN cell: that gyro only). The filters predict over the missing rows
        and update with the gyros present; every output is NaN where no gyro was measured.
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
    computed_correlation : (n, n) array_like, optional
        :func:`fusion_correlation` of ``data`` and ``options.detrend_order``, already computed by the
        caller (the Fusion tab shows it before a run): used instead of computing it again, and not
        reported as given. Ignored when ``correlation`` is given.
    on_partial : callable, optional
        Called from the calling thread with a :class:`PartialFusion` after each block of each filter
        (:func:`partial_blocks`: about :data:`PARTIALS_PER_FILTER`), so that a caller can show the
        outputs while the filters run. It changes none of the numbers (see :func:`_omega`).
    on_rows : callable, optional
        ``on_rows(start, columns)`` with each block of the second pass (``columns``: "fused" (k, n), "vg1",
        "vg2" (k,)), in order: how ``vgyro fuse --output`` writes its file as it goes.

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
    if options.tradeoff:
        run = fuse(data, rate_hz, names, replace(options, tradeoff=False), terms, scaled(progress, 0.0, 0.7),
                   correlation=correlation, computed_correlation=computed_correlation, on_partial=on_partial,
                   on_rows=on_rows)  # fmt: skip
        return replace(run, tradeoff=tradeoff_sweep(run, data, scaled(progress, 0.7, 1.0)))
    period = 1.0 / float(rate_hz)
    samples, n = data.shape
    missing = np.isnan(data)
    complete = ~missing.any(axis=1)
    gaps = not complete.all()
    missing_rows = int(missing.all(axis=1).sum())
    missing_cells = int(missing[~missing.all(axis=1)].sum())
    del missing  # (N, n) booleans: not kept through the run
    report(progress, 0.0)
    rho = None if correlation is None else _checked_correlation(correlation, n)
    if rho is None and computed_correlation is not None:
        rho = _checked_correlation(computed_correlation, n)
    analysis = None  # the noise-term analysis, when the terms are estimated here
    if terms is None:  # with gaps: on the complete rows, joined (see docs/fusion.md)
        measured = data[complete] if gaps else data
        analysis = terms_analysis(
            measured, rate_hz, options.noise_detrend_order, scaled(progress, 0.0, 0.1), names
        )
        terms = tuple(g.joint.terms for g in analysis.gyros)
        if rho is None and not gaps and _same_detrend(options, analysis.settings.correlation_detrend_order):
            rho = analysis.correlation  # that of the data as fused: not computed a second time
    used = checked_terms(names, terms)
    if analysis is not None:
        used = tuple(replace(u, fit_rejected=g.joint.rejected) for u, g in zip(used, analysis.gyros))
    report(progress, _STAGES[0])
    fused = _detrended(data, options.detrend_order, complete)
    if rho is None:  # of the data as fused (already detrended: not a second time), on the rows every gyro has
        rho = correlation_matrix(fused, detrend_order=None)
    q_prime = rrw_covariance([t.K_deg_h15 for t in used], rho, period)
    quant = [t.Q_deg or 0.0 for t in used] if options.quantization_in_r else None
    r = arw_covariance([t.N_deg_rh for t in used], rho, period, quant)
    _check_distinct(r, rho, names)
    warmup = int(options.warmup_fraction * samples)

    def vg1_at(omega_std: float) -> LinearGaussianModel:
        return conventional_model(q_prime, r, omega_var_from_std(omega_std, period), period)

    if options.bandwidth_hz is not None:
        omega_std, vg1_bw = omega_std_for_bandwidth(vg1_at, options.bandwidth_hz, rate_hz)
        omega_source = f"tuned to {options.bandwidth_hz:g} Hz"
    elif options.omega_std is None:
        omega_std, omega_source = default_omega_std(used, period), "K_min sqrt(T) (default)"
    else:
        omega_std, omega_source = float(options.omega_std), "given"
    model1 = vg1_at(omega_std)
    if options.bandwidth_hz is None:
        vg1_bw = filter_bandwidth_hz(model1, rate_hz)
    bandwidth = options.bandwidth_hz if options.bandwidth_hz is not None else vg1_bw
    dyn_warmup = (
        warmup if samples <= DYNAMIC_MAX_SAMPLES else int(options.warmup_fraction * DYNAMIC_MAX_SAMPLES)
    )
    job = ComparisonJob(
        fused, float(rate_hz), warmup, tuple(used), rho, q_prime, r, bandwidth,
        options.compare, options.keep_outputs, dyn_warmup if options.dynamic else None,
    )  # fmt: skip

    def watcher(stage: str) -> Callable[[np.ndarray], None] | None:
        """What ``_omega`` calls after each block of ``stage``: ``on_partial`` with the outputs so far."""
        if on_partial is None:
            return None

        def watch(so_far: np.ndarray) -> None:
            vg1_so_far, vg2_so_far = (so_far, None) if stage == "vg1" else (_read_only(vg1), so_far)
            on_partial(PartialFusion(stage, fused, vg1_so_far, vg2_so_far, warmup, float(rate_hz)))

        return watch

    vg1 = _omega(model1, fused, scaled(progress, _STAGES[0], _STAGES[1]), watcher("vg1"))
    arma, arma_scores = _fit_arma(vg1[warmup:], options, scaled(progress, _STAGES[1], _STAGES[2]))

    def vg2_at(omega: float) -> LinearGaussianModel:
        return arma_model(
            q_prime, r, omega_var_from_std(omega, period), period, arma.ar, arma.ma, arma.sigma2
        )

    if options.bandwidth_hz is not None:
        vg2_omega_std, vg2_bw = omega_std_for_bandwidth(vg2_at, options.bandwidth_hz, rate_hz)
        model2 = vg2_at(vg2_omega_std)
    else:
        vg2_omega_std = omega_std
        model2 = vg2_at(omega_std)
        vg2_bw = filter_bandwidth_hz(model2, rate_hz)
    vg2 = _second_pass(
        fused, vg1, KalmanChannel(model2), on_rows, watcher("vg2"), scaled(progress, _STAGES[2], _STAGES[3])
    )
    mean = fused.mean(axis=1)
    metrics, allan, columns = {}, {}, {}
    for key, x, bw in (("mean", mean, None), ("vg1", vg1, vg1_bw), ("vg2", vg2, vg2_bw)):
        metrics[key], allan[key] = output_metrics(x, rate_hz, warmup, bw)
    further = scaled(progress, _STAGES[3], _STAGES[4])
    side = run_comparison_job(job, scaled(further, 0.0, 0.8 if options.smooth else 1.0))
    allan = {**side.gyro_allan, **allan, **side.allan}
    metrics.update(side.metrics)
    columns.update(side.columns)
    if options.smooth:  # each dropped after its metrics unless kept: bounded memory
        for i, (key, model, bw) in enumerate(
            (("vg1_smoothed", model1, vg1_bw), ("vg2_smoothed", model2, vg2_bw))
        ):
            x = _smoothed(model, fused)
            metrics[key], allan[key] = output_metrics(x, rate_hz, warmup, read_at_hz=bw)
            if options.keep_outputs:
                columns[key] = x
            report(further, 0.9 + 0.1 * i)
    comparison = side.comparison
    dynamic = None
    if options.dynamic:
        stage = scaled(progress, _STAGES[4], 1.0)
        dynamic = dynamic_check(fused, rate_hz, names, model1, model2, dyn_warmup, stage, side.dynamic_rms)
        rms = {"mean": dynamic.mean_rms, "vg1": dynamic.vg1_rms, "vg2": dynamic.vg2_rms, **dynamic.extra_rms}
        metrics = {k: replace(m, dynamic_rms=rms.get(k)) for k, m in metrics.items()}
    report(progress, 1.0)
    std = {key: m.std for key, m in metrics.items()}
    return FusionResult(
        names=tuple(names),
        rate_hz=float(rate_hz),
        samples=samples,
        warmup_samples=warmup,
        fused=fused,
        mean=mean,
        vg1=vg1,
        vg2=vg2,
        single_std=tuple(float(np.nanstd(fused[warmup:, i])) for i in range(n)),
        mean_std=std["mean"],
        vg1_std=std["vg1"],
        vg2_std=std["vg2"],
        ratio=std["vg1"] / std["vg2"],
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
        vg1_bandwidth_hz=vg1_bw,
        vg2_bandwidth_hz=vg2_bw,
        vg2_omega_std=vg2_omega_std,
        bandwidth_hz=bandwidth,
        outputs=columns,
        metrics=metrics,
        comparison=comparison,
        missing_rows=missing_rows,
        missing_cells=missing_cells,
    )


def _second_pass(
    fused: np.ndarray,
    vg1: np.ndarray,
    channel: KalmanChannel,
    on_rows: RowsCallback | None,
    on_vg2: Callable[[np.ndarray], None] | None,
    progress: ProgressCallback | None,
) -> np.ndarray:
    """VG2 over ``fused`` in the blocks of :func:`partial_blocks`, the rows handed to ``on_rows`` as they
    come (the gyros as fused, VG1, VG2); ``on_vg2`` gets VG2 so far after each block."""
    total = fused.shape[0]
    vg2 = np.empty(total)
    report(progress, 0.0)
    for start, stop in partial_blocks(total):
        block = fused[start:stop]
        vg2[start:stop] = channel.update(block)
        if on_rows is not None:
            on_rows(start, {"fused": block, "vg1": vg1[start:stop], "vg2": vg2[start:stop]})
        if on_vg2 is not None:
            on_vg2(_read_only(vg2[:stop]))
        report(progress, stop / total)
    return vg2


def _smoothed(model: LinearGaussianModel, fused: np.ndarray) -> np.ndarray:
    """The RTS-smoothed omega of ``model`` over ``fused``, NaN where no gyro was measured."""
    smoothed = rts_smooth(model, fused, [-1])[:, 0]
    smoothed[np.isnan(fused).all(axis=1)] = np.nan
    return smoothed


def fusion_correlation(data: np.ndarray, detrend_order: int | None) -> np.ndarray:
    """The correlation (n, n) :func:`fuse` computes from ``data`` (N, n) when none is given: of the
    data as fused (each gyro detrended at ``detrend_order`` over its samples present), on the rows
    every gyro has. The same operations as in :func:`fuse`, so the same numbers to the last bit."""
    data = np.asarray(data, dtype=float)
    fused = _detrended(data, detrend_order, ~np.isnan(data).any(axis=1))
    return correlation_matrix(fused, detrend_order=None)


def _same_detrend(options: FusionOptions, correlation_order: int | None) -> bool:
    """Whether the noise analysis's correlation (of its data detrended at ``correlation_order``) is
    that of the data as fused: the same order, after a noise detrend of that order or lower (a
    polynomial of lower order is inside the higher one's fit)."""
    noise = options.noise_detrend_order
    order = options.detrend_order
    return order is not None and order == correlation_order and (noise is None or noise <= order)


def _detrended(data: np.ndarray, order: int | None, complete: np.ndarray) -> np.ndarray:
    """The data to fuse: ``order``'s polynomial removed from each gyro, fitted on its samples present
    (at their own times, so a gap shifts nothing); NaN stay NaN."""
    if order is None:
        return data.copy()
    if complete.all():
        return detrend(data, order)
    out = np.full(data.shape, np.nan)
    index = np.arange(data.shape[0], dtype=float)
    scale = max(1.0, index[-1])
    for j in range(data.shape[1]):
        present = np.isfinite(data[:, j])
        x = 2 * index[present] / scale - 1
        fit = np.polynomial.legendre.Legendre.fit(x, data[present, j], order, domain=[-1, 1])
        out[present, j] = data[present, j] - fit(x)
    return out


def _omega(
    model: LinearGaussianModel,
    z: np.ndarray,
    progress: ProgressCallback | None,
    on_block: Callable[[np.ndarray], None] | None,
) -> np.ndarray:
    """Omega (the last state) of ``model`` filtered over ``z``, block by block.

    A :class:`~vgyro_gui.core.fusion.channels.KalmanChannel` is fed :func:`partial_blocks` of ``z`` in
    turn (its state carried from one to the next; NaN where no gyro was measured); ``on_block``, if
    given, gets the outputs so far (a read-only view) after each. The blocks do not depend on
    ``on_block``, so watching a run changes none of its numbers. Against a single
    :func:`~vgyro_gui.core.kalman.filter.run_filter` call the split changes only the batch engine's
    rounding (measured: 2e-13 to 2e-12 of the output's amplitude on 6,000 samples, 5e-12 on 90,000;
    tests/core/test_fusion.py).
    """
    total = z.shape[0]
    out = np.empty(total)
    stream = KalmanChannel(model)
    report(progress, 0.0)
    for start, stop in partial_blocks(total):
        out[start:stop] = stream.update(z[start:stop])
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


def _fit_arma(
    x: np.ndarray, options: FusionOptions, progress: ProgressCallback | None = None
) -> tuple[ArmaFit, dict[tuple[int, int], float]]:
    """The ARMA model of VG1's output: the fixed order, or the best order by AIC/BIC with every score."""
    if options.arma_selection == "fixed":
        return fit_arma(x, order=options.arma_order, method=options.arma_method, progress=progress), {}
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


def _check_distinct(r: np.ndarray, rho: np.ndarray, names: Sequence[str]) -> None:
    """A DataError naming the most correlated pair when the white noises' covariance ``r`` is
    singular (two gyros with the same noise: one sensor recorded twice), which no filter can weigh."""
    try:
        np.linalg.cholesky(r)
    except np.linalg.LinAlgError:
        off = np.abs(rho - np.eye(len(rho)))
        i, j = np.unravel_index(int(np.argmax(off)), off.shape)
        raise DataError(
            f"{names[i]} and {names[j]} have the same noise (correlation {rho[i, j]:+.4f}): one sensor "
            "recorded twice? The filters cannot weigh them apart; fuse distinct gyros (--gyro-columns, "
            "or one ROS topic with --topic)"
        ) from None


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
    if data.shape[1] > MAX_FUSED_GYROS:
        raise DataError(
            f"fusion of {data.shape[1]} gyros: at most {MAX_FUSED_GYROS} are fused in one run (the filter's "
            "work grows as the cube of their number); fuse a subset"
        )
    needed = samples_needed(options)
    if data.shape[0] < needed:
        raise DataError(
            f"fusion needs at least {needed} samples, got {data.shape[0]} (the ARMA fit of VG1 needs "
            f"{arma_samples_needed(*_largest_order(options))} after the "
            f"{options.warmup_fraction:.0%} warm-up)"
        )
    if np.any(np.isinf(data)):
        raise DataError("the data to fuse contain infinite values")
    complete = int(np.isfinite(data).all(axis=1).sum())
    if complete < needed:
        raise DataError(f"fusion needs at least {needed} samples of every gyro, got {complete}")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise DataError(f"the sample rate must be > 0 Hz, got {rate_hz}")
    if not 0.0 <= options.warmup_fraction < 0.9:
        raise DataError(f"the warm-up fraction must be in [0, 0.9), got {options.warmup_fraction}")
    if options.bandwidth_hz is not None:
        if options.omega_std is not None:
            raise DataError("give either the omega step or the bandwidth, not both")
        check_bandwidth(options.bandwidth_hz, rate_hz)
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
