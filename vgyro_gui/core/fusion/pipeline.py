"""The virtual-gyroscope pipeline (the paper's Sections 2 to 5) and its metrics.

static data -> detrend of the data to fuse (the paper's cubic, order selectable) -> noise terms of each
gyro (the noise-term analysis, by default on the data *not* detrended, so that K is not cut away) ->
VG1 (:func:`~vgyro_gui.core.fusion.models.conventional_model`) -> ARMA model of VG1's output -> VG2
(:func:`~vgyro_gui.core.fusion.models.arma_model`) -> metrics: the 1-sigma of each gyro, of the plain mean, of
VG1 and of VG2 after a warm-up, the ratio VG1/VG2, the Allan deviation of each output, and the dynamic
check of :mod:`vgyro_gui.core.fusion.dynamic`. Choices and their measured effect: ``docs/fusion.md``.
The comparison job (:mod:`~vgyro_gui.core.fusion.comparison_job`: the gyros' own Allan deviations and
the outputs at equal bandwidth) needs no VG1 output, so it runs in a thread of its own while the filters
do, up to 8 gyros (:mod:`~vgyro_gui.core.fusion.beside`: the same numbers; a failed or cancelled stage
stops it). The dynamic check's turntable run goes beside each filter's own pass as a twin record (the
gains computed once for both: :class:`~vgyro_gui.core.fusion.channels.Twin`).

Memory: each output (VG1, the plain mean, VG2, the comparison's three, in that order) is measured as
soon as it is whole and, unless ``keep_outputs`` keeps it, let go before the next is made: beside the
data the run holds one record-length output and its Allan phase at a time (``overwrite_data``: the data
detrended in place; tests/core/test_fusion_memory.py). ``vgyro fuse`` of 12 h x 3 at 1 kHz: see
:mod:`vgyro_gui.commands.fuse`.

A caller may give the noise terms and the correlation (e.g. edited by a user), choose the ARMA order by
AIC/BIC, and watch the outputs while the filters run (``on_partial``): the Fusion tab runs exactly this.
The noise terms' helpers live in :mod:`vgyro_gui.core.fusion.terms` and are re-exported here.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from vgyro_gui.core.allan.deviation import AllanResult
from vgyro_gui.core.correlation import WHOLE_BYTES, correlation_from_sums, correlation_matrix
from vgyro_gui.core.failures import computing
from vgyro_gui.core.fusion.arma import ArmaFit, fit_arma, select_order
from vgyro_gui.core.fusion.bandwidth import omega_std_for_bandwidth
from vgyro_gui.core.fusion.beside import BesideJob
from vgyro_gui.core.fusion.channels import KalmanChannel, Twin
from vgyro_gui.core.fusion.checks import (
    MAX_FUSED_GYROS,
    check_distinct,
    checked_correlation,
    checked_input,
    samples_needed,
)
from vgyro_gui.core.fusion.comparison import Comparison
from vgyro_gui.core.fusion.comparison_job import ComparisonJob, ComparisonOutputs, run_comparison_job
from vgyro_gui.core.fusion.dynamic import DYNAMIC_MAX_SAMPLES, DynamicCheck, dynamic_result, turntable_run
from vgyro_gui.core.fusion.metrics import OutputMetrics, output_metrics, present_std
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
    FusionOptions,
    FusionResult,
    PartialCallback,
    PartialFusion,
)
from vgyro_gui.core.fusion.terms import (
    GyroTermsUsed,
    checked_terms,
    default_omega_std,
    estimate_terms,
    resolve_terms,
    terms_analysis,
)
from vgyro_gui.core.fusion.tradeoff import SWEEP_KEYS, SWEEP_MAX_SAMPLES, Tradeoff, sweep_bandwidths
from vgyro_gui.core.kalman.filter import SEGMENT, LinearGaussianModel
from vgyro_gui.core.kalman.response import ZeroDCGain, filter_bandwidth_hz
from vgyro_gui.core.kalman.smoother import rts_smooth
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.core.preprocess import detrend_present, detrended_blocks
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
    "samples_needed",
    "MAX_FUSED_GYROS",
    "tradeoff_sweep",
]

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
    overwrite_data: bool = False,
) -> FusionResult:
    """Run the whole virtual-gyroscope pipeline on static data.

    Its stages, in order: the checks (:func:`~.checks.checked_input`), the correlation given
    (:func:`_given_correlation`), the noise terms (:func:`_terms_used`), the detrend
    (:func:`_detrended`), Q' and R (:func:`_noise_model`), VG1's model (:func:`_vg1_filter`) and
    run (:func:`_omega`), the ARMA model of its output (:func:`_fit_arma`), VG2's model
    (:func:`_vg2_filter`) and run (:func:`_second_pass`), every output's metrics (:func:`_metrics`),
    the dynamic check (:func:`_with_dynamic_rms`), the result (:func:`_result`); with
    ``options.tradeoff``, the sweep after (:func:`tradeoff_sweep`).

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
    overwrite_data : bool
        Detrend ``data`` (a writeable float64 array the caller no longer needs) in place: the same
        numbers without a second copy of the record (``vgyro fuse``; ignored with ``options.tradeoff``,
        whose sweep reads the data again).

    Returns
    -------
    FusionResult

    Raises
    ------
    DataError
        Data, options, terms or correlation the pipeline cannot use (the message names the gyro or
        the parameter).
    """
    data, names = checked_input(data, rate_hz, names, options)
    if options.tradeoff:
        run = fuse(data, rate_hz, names, replace(options, tradeoff=False), terms, scaled(progress, 0.0, 0.7),
                   correlation=correlation, computed_correlation=computed_correlation, on_partial=on_partial,
                   on_rows=on_rows)  # fmt: skip
        return replace(run, tradeoff=tradeoff_sweep(run, data, scaled(progress, 0.7, 1.0)))
    samples = data.shape[0]
    holes = _holes(data)
    report(progress, 0.0)
    rho = _given_correlation(correlation, computed_correlation, data.shape[1])
    used, rho = _terms_used(
        data, rate_hz, names, options, terms, rho, holes, scaled(progress, 0.0, _STAGES[0])
    )
    report(progress, _STAGES[0])
    fused = _detrended(data, options.detrend_order, overwrite_data)
    noise = _noise_model(fused, used, rho, options, rate_hz, names)
    warmup = int(options.warmup_fraction * samples)
    filter1, omega_source = _vg1_filter(noise, options, rate_hz)
    dyn_warmup = _dynamic_warmup(samples, warmup, options)
    bandwidth = options.bandwidth_hz if options.bandwidth_hz is not None else filter1.bandwidth_hz
    further = options.keep_outputs and options.keep_further  # the comparison's series kept
    job = ComparisonJob(
        fused, float(rate_hz), warmup, noise.used, noise.rho, noise.q_prime, noise.r, bandwidth,
        options.compare, further, dyn_warmup if options.dynamic else None,
    )  # fmt: skip
    watch = _Watcher(on_partial, fused, warmup, float(rate_hz))
    comparison = BesideJob(partial(run_comparison_job, job), len(names), "fusion-comparison", samples)
    turntable = turntable_run(fused, rate_hz) if options.dynamic else None  # beside each filter's pass
    twins = (None, None) if turntable is None else (Twin(turntable.z), Twin(turntable.z))
    try:
        vg1 = _omega(filter1.model, fused, scaled(progress, _STAGES[0], _STAGES[1]), watch.vg1, twins[0])
        arma, arma_scores = _fit_arma(vg1[warmup:], options, scaled(progress, _STAGES[1], _STAGES[2]))
        filter2 = _vg2_filter(noise, arma, filter1, options, rate_hz)
        watch.first = vg1 if on_partial is not None else None
        # each output's metrics as soon as it is whole, the output let go after them unless kept or still
        # needed: one record-length output (and its Allan phase) at a time, not three
        kept = _Kept(options.keep_outputs)
        found = {"vg1": output_metrics(vg1, float(rate_hz), warmup, filter1.bandwidth_hz)}
        written, vg1 = (vg1 if on_rows is not None else None), kept(vg1)
        mean = fused.mean(axis=1)
        found["mean"] = output_metrics(mean, float(rate_hz), warmup)
        mean = kept(mean)
        vg2 = _second_pass(
            fused,
            written,
            KalmanChannel(filter2.model, twins[1]),
            on_rows,
            watch.vg2,
            scaled(progress, _STAGES[2], _STAGES[3]),
        )
        del written
        found["vg2"] = output_metrics(vg2, float(rate_hz), warmup, filter2.bandwidth_hz)
        vg2 = kept(vg2)
        outputs = _Outputs(fused, mean, vg1, vg2, filter1, filter2, warmup, float(rate_hz))
        metrics, allan, columns, side = _metrics(
            outputs, found, comparison, options, scaled(progress, _STAGES[3], _STAGES[4])
        )
        dynamic = None
        if turntable is not None and twins[0] is not None and twins[1] is not None:
            vg1_run, vg2_run = twins[0].output, twins[1].output
            extra = side.dynamic_rms
            dynamic = dynamic_result(turntable, rate_hz, names, vg1_run, vg2_run, dyn_warmup, extra)
            metrics = _with_dynamic_rms(metrics, dynamic)
    finally:  # at once when a stage failed or was cancelled; a no-op once it is done
        comparison.stop()
    report(progress, 1.0)
    return _result(
        outputs, names, options, noise, holes, (arma, arma_scores), omega_source, correlation is not None,
        (metrics, allan, columns, side.comparison), dynamic, bandwidth,
    )  # fmt: skip


def _result(
    outputs: _Outputs,
    names: Sequence[str],
    options: FusionOptions,
    noise: _NoiseModel,
    holes: _Holes,
    arma_fit: tuple[ArmaFit, dict[tuple[int, int], float]],
    omega_source: str,
    correlation_given: bool,
    found: tuple[dict[str, OutputMetrics], dict[str, AllanResult], dict[str, np.ndarray], Comparison | None],
    dynamic: DynamicCheck | None,
    bandwidth: float,
) -> FusionResult:
    """The last stage: the :class:`FusionResult` of the run (``arma_fit``: the ARMA model and the
    scores of the orders tried; ``found``: the metrics, deviations and kept series by key, and the
    comparison)."""
    fused, warmup = outputs.fused, outputs.warmup
    filter1, filter2 = outputs.filter1, outputs.filter2
    arma, arma_scores = arma_fit
    metrics, allan, columns, comparison = found
    return FusionResult(
        names=tuple(names),
        rate_hz=outputs.rate_hz,
        samples=fused.shape[0],
        warmup_samples=warmup,
        fused=fused,
        mean=outputs.mean,
        vg1=outputs.vg1,
        vg2=outputs.vg2,
        single_std=tuple(present_std(fused[warmup:, i]) for i in range(fused.shape[1])),  # no copy of a gyro
        mean_std=metrics["mean"].std,
        vg1_std=metrics["vg1"].std,
        vg2_std=metrics["vg2"].std,
        ratio=metrics["vg1"].std / metrics["vg2"].std,
        arma=arma,
        arma_selection=options.arma_selection,
        arma_scores=arma_scores,
        omega_std=filter1.omega_std,
        omega_std_source=omega_source,
        quantization_in_r=options.quantization_in_r,
        terms=noise.used,
        correlation=noise.rho,
        correlation_given=correlation_given,
        vg1_model=filter1.model,
        vg2_model=filter2.model,
        allan=allan,
        dynamic=dynamic,
        vg1_bandwidth_hz=filter1.bandwidth_hz,
        vg2_bandwidth_hz=filter2.bandwidth_hz,
        vg2_omega_std=filter2.omega_std,
        bandwidth_hz=bandwidth,
        outputs=columns,
        metrics=metrics,
        comparison=comparison,
        missing_rows=holes.missing_rows,
        missing_cells=holes.missing_cells,
    )


@dataclass(frozen=True)
class _Holes:
    """Where the data to fuse have no sample: ``complete`` (N,) rows where every gyro has one; the
    rows where none has one, and the missing cells of the other rows."""

    complete: np.ndarray
    missing_rows: int
    missing_cells: int

    @property
    def gaps(self) -> bool:
        """Whether any sample is missing."""
        return not self.complete.all()


def _holes(data: np.ndarray) -> _Holes:
    """The :class:`_Holes` of ``data`` (N, n) (NaN where a sample is missing); the (N, n) booleans
    are not kept through the run (the cells of the empty rows counted out, not indexed out)."""
    missing = np.isnan(data)
    empty = missing.all(axis=1)
    rows = int(np.count_nonzero(empty))  # counted, not summed nor indexed: no copy of the cells
    return _Holes(~missing.any(axis=1), rows, int(np.count_nonzero(missing)) - rows * data.shape[1])


def _given_correlation(
    correlation: np.ndarray | None, computed_correlation: np.ndarray | None, n: int
) -> np.ndarray | None:
    """The correlation a caller gave (checked), else the one it computed, else None."""
    if correlation is not None:
        return checked_correlation(correlation, n)
    if computed_correlation is not None:
        return checked_correlation(computed_correlation, n)
    return None


def _terms_used(
    data: np.ndarray,
    rate_hz: float,
    names: Sequence[str],
    options: FusionOptions,
    terms: Sequence[NoiseTerms | GyroTermsUsed] | None,
    rho: np.ndarray | None,
    holes: _Holes,
    progress: ProgressCallback | None,
) -> tuple[tuple[GyroTermsUsed, ...], np.ndarray | None]:
    """The noise terms: those given, checked, or estimated by the noise-term analysis of
    ``data`` (with gaps: on its complete rows, joined; see docs/fusion.md), whose correlation is
    then taken for ``rho`` when it is that of the data as fused. Returns the terms used and ``rho``
    (still None when it is to be computed from the data as fused)."""
    if terms is not None:
        return checked_terms(names, terms), rho
    measured = data[holes.complete] if holes.gaps else data
    analysis = terms_analysis(measured, rate_hz, options.noise_detrend_order, progress, names)
    found = tuple(g.joint.terms for g in analysis.gyros)
    if rho is None and not holes.gaps and _same_detrend(options, analysis.settings.correlation_detrend_order):
        rho = analysis.correlation  # that of the data as fused: not computed a second time
    used = checked_terms(names, found)
    return tuple(replace(u, fit_rejected=g.joint.rejected) for u, g in zip(used, analysis.gyros)), rho


@dataclass(frozen=True)
class _NoiseModel:
    """What every filter is built from: the terms used, the correlation rho, the rate random walks'
    covariance Q' and the white noises' R (both in the filter's units), the sample period [s]."""

    used: tuple[GyroTermsUsed, ...]
    rho: np.ndarray
    q_prime: np.ndarray
    r: np.ndarray
    period: float


def _noise_model(
    fused: np.ndarray,
    used: tuple[GyroTermsUsed, ...],
    rho: np.ndarray | None,
    options: FusionOptions,
    rate_hz: float,
    names: Sequence[str],
) -> _NoiseModel:
    """Q' and R from the terms and rho (rho computed from ``fused``, the data as fused, on
    the rows every gyro has, when not known yet); a DataError when two gyros cannot be told apart."""
    period = 1.0 / float(rate_hz)
    if rho is None:  # of the data as fused (already detrended: not a second time)
        rho = correlation_matrix(fused, detrend_order=None)
    q_prime = rrw_covariance([t.K_deg_h15 for t in used], rho, period)
    quant = [t.Q_deg or 0.0 for t in used] if options.quantization_in_r else None
    r = arw_covariance([t.N_deg_rh for t in used], rho, period, quant)
    check_distinct(r, rho, names)
    return _NoiseModel(tuple(used), rho, q_prime, r, period)


@dataclass(frozen=True)
class _Filter:
    """One virtual gyroscope: its model, its omega step [deg/s] and its bandwidth [Hz]."""

    model: LinearGaussianModel
    omega_std: float
    bandwidth_hz: float


def _vg1_filter(noise: _NoiseModel, options: FusionOptions, rate_hz: float) -> tuple[_Filter, str]:
    """VG1, the conventional model (Eq. 7-12), with the omega step tuned to the options'
    bandwidth, given, or the default K_min sqrt(T); and where that step came from."""
    period = noise.period

    def vg1_at(omega_std: float) -> LinearGaussianModel:
        return conventional_model(noise.q_prime, noise.r, omega_var_from_std(omega_std, period), period)

    if options.bandwidth_hz is not None:
        omega_std, bandwidth = omega_std_for_bandwidth(vg1_at, options.bandwidth_hz, rate_hz)
        return _Filter(vg1_at(omega_std), omega_std, bandwidth), f"tuned to {options.bandwidth_hz:g} Hz"
    if options.omega_std is None:
        omega_std, source = default_omega_std(noise.used, period), "K_min sqrt(T) (default)"
    else:
        omega_std, source = float(options.omega_std), "given"
    model = vg1_at(omega_std)
    try:
        bandwidth = filter_bandwidth_hz(model, rate_hz)
    except ZeroDCGain as exc:
        raise DataError(
            f"the omega step {omega_std:.3g} deg/s ({source}) is too small: VG1 passes no measurable part "
            f"of a rate ({exc}); give a larger omega step or a bandwidth"
        ) from None
    return _Filter(model, omega_std, bandwidth), source


def _vg2_filter(
    noise: _NoiseModel, arma: ArmaFit, vg1: _Filter, options: FusionOptions, rate_hz: float
) -> _Filter:
    """VG2, the ARMA model (Eq. 20-25) with VG1's ARMA fit, at the options' bandwidth, else
    with VG1's omega step."""
    period = noise.period

    def vg2_at(omega: float) -> LinearGaussianModel:
        return arma_model(
            noise.q_prime, noise.r, omega_var_from_std(omega, period), period, arma.ar, arma.ma, arma.sigma2
        )

    if options.bandwidth_hz is not None:
        omega_std, bandwidth = omega_std_for_bandwidth(vg2_at, options.bandwidth_hz, rate_hz)
        return _Filter(vg2_at(omega_std), omega_std, bandwidth)
    model = vg2_at(vg1.omega_std)
    return _Filter(model, vg1.omega_std, filter_bandwidth_hz(model, rate_hz))


def _dynamic_warmup(samples: int, warmup: int, options: FusionOptions) -> int:
    """The dynamic check's warm-up [samples]: the run's, or that fraction of the check's own length."""
    return warmup if samples <= DYNAMIC_MAX_SAMPLES else int(options.warmup_fraction * DYNAMIC_MAX_SAMPLES)


class _Watcher:
    """What :func:`_omega` calls after each block of a filter: ``on_partial`` with the outputs so far
    (``vg1`` during VG1; ``vg2`` during VG2, with VG1's whole output, ``first``, once it is set)."""

    def __init__(self, on_partial: PartialCallback | None, fused: np.ndarray, warmup: int, rate_hz: float):
        self.on_partial, self.fused, self.warmup, self.rate_hz = on_partial, fused, warmup, rate_hz
        self.first: np.ndarray | None = None

    @property
    def vg1(self) -> Callable[[np.ndarray], None] | None:
        return None if self.on_partial is None else self._vg1

    @property
    def vg2(self) -> Callable[[np.ndarray], None] | None:
        return None if self.on_partial is None else self._vg2

    def _vg1(self, so_far: np.ndarray) -> None:
        assert self.on_partial is not None
        self.on_partial(PartialFusion("vg1", self.fused, so_far, None, self.warmup, self.rate_hz))

    def _vg2(self, so_far: np.ndarray) -> None:
        assert self.on_partial is not None and self.first is not None
        first = _read_only(self.first)
        self.on_partial(PartialFusion("vg2", self.fused, first, so_far, self.warmup, self.rate_hz))


@dataclass(frozen=True)
class _Outputs:
    """The data as fused (N, n), their plain mean, VG1's and VG2's outputs (N,), all deg/s; the two
    filters, the warm-up [samples] and the sample rate [Hz]."""

    fused: np.ndarray
    mean: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray
    filter1: _Filter
    filter2: _Filter
    warmup: int
    rate_hz: float


class _Kept:
    """What :func:`fuse` does with a record-length output once its metrics are taken: kept in the
    result with ``keep_outputs`` (the GUI plots them), else let go (an empty array in its place)."""

    def __init__(self, keep: bool) -> None:
        self.keep = keep

    def __call__(self, series: np.ndarray) -> np.ndarray:
        return series if self.keep else np.empty(0)


def _metrics(
    outputs: _Outputs,
    found: dict[str, tuple[OutputMetrics, AllanResult]],
    comparison: BesideJob[ComparisonOutputs],
    options: FusionOptions,
    progress: ProgressCallback | None,
) -> tuple[dict[str, OutputMetrics], dict[str, AllanResult], dict[str, np.ndarray], ComparisonOutputs]:
    """The metrics and Allan deviation of every output (``found``: the mean's, VG1's and VG2's, each
    taken as soon as it was whole; the outputs of the comparison job, waited for, and the gyros' own
    deviations; the smoothed VG1 and VG2 with ``options.smooth``, each dropped after its metrics unless
    kept: bounded memory). Returns the metrics, the deviations and the kept series by key, and the
    comparison job's outputs."""
    rate_hz, warmup = outputs.rate_hz, outputs.warmup
    metrics, allan, columns = {}, {}, {}
    for key in ("mean", "vg1", "vg2"):
        metrics[key], allan[key] = found[key]
    side = comparison.result(scaled(progress, 0.0, 0.8 if options.smooth else 1.0))
    report(progress, 0.8 if options.smooth else 1.0)
    allan = {**side.gyro_allan, **allan, **side.allan}
    metrics.update(side.metrics)
    columns.update(side.columns)
    if options.smooth:
        smoothed = (("vg1_smoothed", outputs.filter1), ("vg2_smoothed", outputs.filter2))
        for i, (key, fil) in enumerate(smoothed):
            x = _smoothed(fil.model, outputs.fused)
            metrics[key], allan[key] = output_metrics(x, rate_hz, warmup, read_at_hz=fil.bandwidth_hz)
            if options.keep_outputs and options.keep_further:
                columns[key] = x
            report(progress, 0.9 + 0.1 * i)
    return metrics, allan, columns, side


def _with_dynamic_rms(metrics: dict[str, OutputMetrics], dynamic: DynamicCheck) -> dict[str, OutputMetrics]:
    """Each output's metrics with its RMS error under the dynamic check's motion."""
    rms = {"mean": dynamic.mean_rms, "vg1": dynamic.vg1_rms, "vg2": dynamic.vg2_rms, **dynamic.extra_rms}
    return {k: replace(m, dynamic_rms=rms.get(k)) for k, m in metrics.items()}


def _second_pass(
    fused: np.ndarray,
    vg1: np.ndarray | None,
    channel: KalmanChannel,
    on_rows: RowsCallback | None,
    on_vg2: Callable[[np.ndarray], None] | None,
    progress: ProgressCallback | None,
) -> np.ndarray:
    """VG2 over ``fused`` in the blocks of :func:`partial_blocks`, the rows handed to ``on_rows`` as they
    come (the gyros as fused, VG1, VG2; ``vg1`` is needed only for them); ``on_vg2`` gets VG2 so far
    after each block."""
    total = fused.shape[0]
    vg2 = np.empty(total)
    report(progress, 0.0)
    for start, stop in partial_blocks(total):
        block = fused[start:stop]
        vg2[start:stop] = channel.update(block)
        if on_rows is not None:
            assert vg1 is not None  # given with on_rows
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
    every gyro has. The same operations as in :func:`fuse`, so the same numbers to the last bit; on a
    record past :data:`~vgyro_gui.core.correlation.WHOLE_BYTES` without missing samples, without the
    detrended copy (:func:`_blocked_fusion_correlation`: 1.2 GB fewer for 12 h x 3 at 1 kHz, the
    Fusion tab's correlation at open)."""
    data = np.asarray(data, dtype=float)
    if detrend_order is None:  # the data as fused are the data
        return correlation_matrix(data, detrend_order=None)
    if data.ndim == 2 and data.nbytes > WHOLE_BYTES and np.isfinite(np.add.reduce(data, axis=None)):
        return _blocked_fusion_correlation(data, detrend_order)
    fused = _detrended(data, detrend_order)
    return correlation_matrix(fused, detrend_order=None)


def _blocked_fusion_correlation(data: np.ndarray, detrend_order: int) -> np.ndarray:
    """:func:`correlation_matrix` of ``detrend(data, detrend_order)`` from its blocks, made twice
    (:func:`~vgyro_gui.core.preprocess.detrended_blocks`: the detrended array's rows, bit for bit):
    first for the column means, summed row after row as ``mean(axis=0)`` of the whole array sums
    them, then for the sums of products of the centred blocks, in the blocks the whole array's
    correlation takes. The same numbers (tested) without an array of the record's size."""
    total = np.zeros(data.shape[1])
    for block in detrended_blocks(data, detrend_order):
        total = np.add.reduce(np.concatenate((total[None], block)), axis=0)
    mean = total / data.shape[0]
    products = np.zeros((data.shape[1], data.shape[1]))
    squares = np.zeros(data.shape[1])
    for block in detrended_blocks(data, detrend_order):
        block -= mean
        products += block.T @ block
        squares += np.einsum("ij,ij->j", block, block)
    return correlation_from_sums(products, squares)


def _same_detrend(options: FusionOptions, correlation_order: int | None) -> bool:
    """Whether the noise analysis's correlation (of its data detrended at ``correlation_order``) is
    that of the data as fused: the same order, after a noise detrend of that order or lower (a
    polynomial of lower order is inside the higher one's fit)."""
    noise = options.noise_detrend_order
    order = options.detrend_order
    return order is not None and order == correlation_order and (noise is None or noise <= order)


def _detrended(data: np.ndarray, order: int | None, overwrite: bool = False) -> np.ndarray:
    """The data to fuse: ``order``'s polynomial removed from each gyro, fitted on its samples present
    (at their own times, so a gap shifts nothing: :func:`~vgyro_gui.core.preprocess.detrend_present`);
    NaN stay NaN; with ``overwrite`` in ``data`` itself when it is writeable."""
    overwrite = overwrite and data.flags.writeable
    if order is None:
        return data if overwrite else data.copy()
    return detrend_present(data, order, overwrite)


def _omega(
    model: LinearGaussianModel,
    z: np.ndarray,
    progress: ProgressCallback | None,
    on_block: Callable[[np.ndarray], None] | None,
    twin: Twin | None = None,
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
    stream = KalmanChannel(model, twin)  # the dynamic check's run beside, if given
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


def tradeoff_sweep(
    result: FusionResult, data: np.ndarray, progress: ProgressCallback | None = None
) -> Tradeoff:
    """Each method's 1-sigma at each bandwidth of :func:`~.tradeoff.sweep_bandwidths`, for the run
    ``result`` of ``data`` (the data it was given, before detrending).

    A bandwidth no omega step reaches, or whose filters cannot be computed (a gain that does not
    settle: :func:`~vgyro_gui.core.failures.computing`), is left out and listed in ``unreachable_hz``.

    Raises
    ------
    DataError
        When no bandwidth of the sweep is reachable (the message of the first one's).
    """
    part = np.asarray(data)[:SWEEP_MAX_SAMPLES]
    bandwidths = sweep_bandwidths(result.rate_hz)
    std = {key: np.full(bandwidths.size, np.nan) for key in SWEEP_KEYS}
    base = FusionOptions(warmup_fraction=result.warmup_samples / result.samples, dynamic=False)
    base = replace(base, quantization_in_r=result.quantization_in_r)
    reached = np.zeros(bandwidths.size, dtype=bool)
    doubtful = []
    first_refusal: DataError | None = None
    report(progress, 0.0)
    for i, hz in enumerate(bandwidths):
        try:
            with computing(f"the fusion at {hz:g} Hz"):
                run = fuse(
                    part,
                    result.rate_hz,
                    result.names,
                    replace(base, bandwidth_hz=float(hz)),
                    result.terms,
                    scaled(progress, i / bandwidths.size, (i + 1) / bandwidths.size),
                    correlation=result.correlation,
                )
        except DataError as exc:
            first_refusal = first_refusal or exc
            continue
        reached[i] = True
        for key in SWEEP_KEYS:
            std[key][i] = run.metrics[key].std
        if any(run.metrics[key].doubtful for key in SWEEP_KEYS):
            doubtful.append(float(hz))
    report(progress, 1.0)
    if not reached.any() and first_refusal is not None:
        raise DataError(f"no bandwidth of the sweep is reachable: {first_refusal}")
    unreachable = tuple(float(hz) for hz in bandwidths[~reached])
    kept = {key: values[reached] for key, values in std.items()}
    return Tradeoff(bandwidths[reached], kept, int(part.shape[0]), unreachable, tuple(doubtful))
