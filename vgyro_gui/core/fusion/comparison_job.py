"""The part of a fusion that needs no VG1 output: each gyro's Allan deviation, the comparison outputs at
equal bandwidth (:mod:`~vgyro_gui.core.fusion.comparison`) with their metrics, and their RMS in the
dynamic check (its turntable run beside each output's own pass, a
:class:`~vgyro_gui.core.fusion.channels.Twin`: the full model's gains are computed once for both).

:func:`~vgyro_gui.core.fusion.pipeline.fuse` starts it in a thread of its own
(:class:`~vgyro_gui.core.fusion.beside.BesideJob`) before VG1 and takes its outputs once VG2 has run: it needs
nothing the filters give, and its array work (the Kalman engines' blocks, the Allan sums) releases the
GIL, so on 2 cores it runs beside the filters, the ARMA fit and the second pass. Its inputs are one
picklable value; in a worker process it gave the same numbers to the bit, but on this project's 2-core
VM no time (see docs/fusion.md, "Where the time goes"); in a thread it costs no copy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vgyro_gui.core.allan.deviation import AllanResult
from vgyro_gui.core.fusion.channels import run_channel
from vgyro_gui.core.fusion.comparison import Comparison, build_comparison
from vgyro_gui.core.fusion.dynamic import turntable_run, twin_rms
from vgyro_gui.core.fusion.full_model import gauss_markov_fit
from vgyro_gui.core.fusion.metrics import OutputMetrics, output_metrics
from vgyro_gui.core.fusion.models import arw_covariance
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.core.progress import ProgressCallback, report


@dataclass(frozen=True, eq=False)
class ComparisonJob:
    """What the job needs (picklable). Rates in deg/s.

    Attributes
    ----------
    fused : (N, n) the gyros as fused (detrended), NaN where not measured.
    rate_hz, warmup : sample rate, Hz; leading samples left out of the 1-sigma.
    terms, correlation : the noise terms used and rho.
    rrw_cov, arw_cov : Q' and R of the conventional model.
    bandwidth_hz : the bandwidth the comparison methods are tuned to, Hz.
    compare : build and run the comparison (else: the gyros' Allan deviations only).
    keep_outputs : return the comparison outputs' series.
    dynamic_warmup : the dynamic check's warm-up, samples; None: no dynamic check.
    """

    fused: np.ndarray
    rate_hz: float
    warmup: int
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray
    rrw_cov: np.ndarray
    arw_cov: np.ndarray
    bandwidth_hz: float
    compare: bool
    keep_outputs: bool
    dynamic_warmup: int | None


@dataclass(frozen=True, eq=False)
class ComparisonOutputs:
    """The job's results: ``gyro_allan`` by gyro name; ``metrics``, ``allan``, ``columns`` (when kept)
    and ``dynamic_rms`` (deg/s) by comparison key; ``comparison`` None when not asked for."""

    gyro_allan: dict[str, AllanResult]
    comparison: Comparison | None = None
    metrics: dict[str, OutputMetrics] = field(default_factory=dict)
    allan: dict[str, AllanResult] = field(default_factory=dict)
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    dynamic_rms: dict[str, float] = field(default_factory=dict)


def run_comparison_job(job: ComparisonJob, progress: ProgressCallback | None = None) -> ComparisonOutputs:
    """Run ``job``; ``progress`` gets the fraction done (raise ``Cancelled`` from it to stop)."""
    report(progress, 0.0)
    names = [t.name for t in job.terms]
    gyro_allan = {
        name: output_metrics(job.fused[:, i], job.rate_hz, job.warmup)[1] for i, name in enumerate(names)
    }
    if not job.compare:
        report(progress, 1.0)
        return ComparisonOutputs(gyro_allan)
    period = 1.0 / job.rate_hz
    white = arw_covariance([t.N_deg_rh for t in job.terms], job.correlation, period)
    states = [gauss_markov_fit(t.name, t.B_deg_h, _floor_tau(gyro_allan[t.name])) for t in job.terms]
    comparison = build_comparison(
        job.bandwidth_hz, job.rate_hz, job.rrw_cov, job.arw_cov, white, job.correlation, states
    )
    result = ComparisonOutputs(gyro_allan, comparison)
    run = None if job.dynamic_warmup is None else turntable_run(job.fused, job.rate_hz)
    channels = comparison.channels(None if run is None else run.z)
    for i, (key, channel) in enumerate(channels.items()):  # one at a time, each dropped unless kept
        x = run_channel(channel, job.fused)
        result.metrics[key], result.allan[key] = output_metrics(x, job.rate_hz, job.warmup, job.bandwidth_hz)
        if job.keep_outputs:
            result.columns[key] = x
        del x  # else the next channel's output is made while this one is still held (a column more)
        if run is not None and channel.twin is not None and job.dynamic_warmup is not None:
            result.dynamic_rms.update(twin_rms(run, {key: channel.twin.output}, job.dynamic_warmup))
        report(progress, (i + 1) / len(channels))
    report(progress, 1.0)
    return result


def _floor_tau(allan: AllanResult) -> float:
    """The tau (s) where a gyro's Allan deviation is lowest: where its flicker floor lies."""
    adev = np.where(np.isfinite(allan.adev), allan.adev, np.inf)
    return float(allan.tau[int(np.argmin(adev))])
