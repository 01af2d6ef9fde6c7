"""The per-recording noise analysis shared by ``vgyro analyze`` and the Allan tab.

For each gyro: the Allan deviation on the display grid, the joint five-term fit (always on the
octave grid, see :mod:`vgyro_gui.core.noise.fit`), each term's range where it dominates the joint model
(:func:`~vgyro_gui.core.noise.seeding.dominant_segments`) and a range fit over each;
for the array: the correlation of the detrended drift. Long work reports progress and can be
cancelled (raise :class:`~vgyro_gui.core.progress.Cancelled` from the callback). The gyros are
analysed in threads of their own, at most one per core (:func:`_analyze_gyros`: the same numbers as one
after the other).

Tones found in each gyro's spectrum (:mod:`vgyro_gui.core.tones`) enter its joint fit as IEEE Std
952's sinusoidal term; a recording's temperature channel gives each gyro's thermal fit
(:mod:`vgyro_gui.core.thermal`, ``GyroAnalysis.thermal``), removed first with
``AnalysisSettings.temp_compensate``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

import numpy as np

from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation, tau_grid
from vgyro_gui.core.blas_threads import single_blas_thread
from vgyro_gui.core.channel_kinds import data_unit
from vgyro_gui.core.correlation import PAPER_DETREND_ORDER, correlation_matrix
from vgyro_gui.core.failures import computing
from vgyro_gui.core.gridded import PARALLEL_WORK_BYTES, DataQuality, prepare
from vgyro_gui.core.noise.fit import JointFit, RangeFit, fit_joint, fit_range
from vgyro_gui.core.noise.seeding import dominant_segments
from vgyro_gui.core.noise.segments import TauRange
from vgyro_gui.core.preprocess import detrend_present
from vgyro_gui.core.progress import ProgressCallback, report, scaled
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.thermal import thermal_analysis
from vgyro_gui.core.tones import Tone, find_tones
from vgyro_gui.errors import DataError

#: fewest samples a noise analysis accepts (a 10 s recording at 100 Hz has 1000)
MIN_SAMPLES = 100
#: most taus the range fits use: their AVAR covariance costs the square of the taus (``--taus all`` on
#: 20,000 samples, 5,000 taus, ran past 5 min and 7 GB); a denser grid is fitted on the octave one,
#: which holds the same information (neighbouring overlapping estimates are almost fully correlated)
MAX_FIT_TAUS = 512

DETREND_NOTE = (
    "detrending removes the long-tau power that carries rate random walk (K) and rate ramp (R): "
    "they come out too low, or not at all"
)


@dataclass(frozen=True)
class AnalysisSettings:
    """What the analysis does.

    Attributes
    ----------
    taus : the display grid of the Allan deviation ("octave", "decade", "log", "all").
    detrend_order : polynomial order removed before the noise analysis (None: no detrend, the default).
    correlation_detrend_order : order removed before the correlation (3, as in the paper).
    fit_tau_range : ``(tau_min, tau_max)`` [s] of the joint fit, set by hand (None: automatic, the
        short taus bent by the sensor's bandwidth left out; see :mod:`vgyro_gui.core.noise.quality`).
    segment : "all" (every sample, gaps as missing samples; the default), "longest" (the longest
        gap-free segment only) or "static" (the static stretches only, motion as gaps, see
        :mod:`vgyro_gui.core.gridded`).
    despike : remove the spikes found as gaps (they are reported either way).
    temp_compensate : remove each gyro's thermal model (a temperature channel's, see
        :mod:`vgyro_gui.core.thermal`) before the noise analysis.
    """

    taus: str = "octave"
    detrend_order: int | None = None
    correlation_detrend_order: int | None = PAPER_DETREND_ORDER
    fit_tau_range: tuple[float, float] | None = None
    segment: str = "all"
    despike: bool = False
    temp_compensate: bool = False

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            "taus": self.taus,
            "detrend_order": self.detrend_order,
            "correlation_detrend_order": self.correlation_detrend_order,
            "joint_fit_taus": "octave",
            "fit_tau_range_s": None if self.fit_tau_range is None else list(self.fit_tau_range),
            "segment": self.segment,
            "despike": self.despike,
            "temp_compensate": self.temp_compensate,
        }


@dataclass(frozen=True)
class GyroAnalysis:
    """One gyro's analysis: ``allan`` on the display grid, ``joint`` fitted on ``octave`` (the octave
    grid's AllanResult, the same object as ``allan`` on that grid); ``notes`` about its fit (the
    bandwidth cut, a poor fit)."""

    name: str
    allan: object
    joint: JointFit
    segments: tuple[TauRange, ...]
    range_fits: tuple[RangeFit, ...]
    octave: object = None
    notes: tuple[str, ...] = ()
    thermal: object = None  # core.thermal.ThermalFit when the recording has a temperature channel


@dataclass(frozen=True)
class RecordingAnalysis:
    """A whole recording's analysis; ``notes`` are the things a user should be told; ``samples`` is
    the number used; ``quality`` the gaps and spikes (None from :func:`analyze_array`)."""

    rate_hz: float
    samples: int
    gyros: tuple[GyroAnalysis, ...]
    correlation: np.ndarray
    settings: AnalysisSettings
    notes: tuple[str, ...]
    quality: DataQuality | None = None


@dataclass(frozen=True)
class GyroMeasures:
    """What one gyro's fits start from, none of it needing the AVAR correlation: its ``tones``, its
    Allan deviation on the ``octave`` grid and on the display grid (``allan``, the same object on that
    grid)."""

    name: str
    tones: tuple[Tone, ...]
    octave: AllanResult
    allan: AllanResult


def analyze_gyro(
    rate_deg_s: np.ndarray,
    rate_hz: float,
    name: str,
    taus: str = "octave",
    progress: ProgressCallback | None = None,
    fit_tau_range: tuple[float, float] | None = None,
    unit: str = "deg/s",
) -> GyroAnalysis:
    """Analyse one gyro's rate [deg/s] sampled at ``rate_hz`` [Hz]; NaN marks a missing sample;
    ``fit_tau_range`` [s]: the joint fit's taus set by hand (see :class:`AnalysisSettings`); ``unit``:
    the samples' unit as the notes say it (m/s^2 for an accelerometer). :func:`measure_gyro`, then
    :func:`fit_gyro`.

    Raises
    ------
    DataError
        With fewer than :data:`MIN_SAMPLES` samples present.
    """
    measures = measure_gyro(rate_deg_s, rate_hz, name, taus, scaled(progress, 0.0, 0.8))
    return fit_gyro(measures, scaled(progress, 0.8, 1.0), fit_tau_range, unit)


def measure_gyro(
    rate_deg_s: np.ndarray,
    rate_hz: float,
    name: str,
    taus: str = "octave",
    progress: ProgressCallback | None = None,
) -> GyroMeasures:
    """The first part of :func:`analyze_gyro`: the tones and the Allan deviations of one gyro's rate
    [deg/s] at ``rate_hz`` [Hz]: nearly all of its time (0.47-0.55 s of CPU of 0.52-0.6 for 8 h at 100 Hz).

    Raises
    ------
    DataError
        With fewer than :data:`MIN_SAMPLES` samples present.
    """
    x = np.asarray(rate_deg_s, dtype=float)
    present = int(np.count_nonzero(~np.isnan(x)))
    if present < MIN_SAMPLES:
        raise DataError(f"gyro {name}: {present} samples, the noise analysis needs at least {MIN_SAMPLES}")
    tones = find_tones(x, rate_hz, scaled(progress, 0.0, 0.25))
    octave = allan_deviation(x, rate_hz, taus="octave", progress=scaled(progress, 0.25, 0.7))
    allan = (
        octave if taus == "octave" else allan_deviation(x, rate_hz, taus, progress=scaled(progress, 0.7, 1.0))
    )
    report(progress, 1.0)
    return GyroMeasures(name, tones, octave, allan)


def fit_gyro(
    measures: GyroMeasures,
    progress: ProgressCallback | None = None,
    fit_tau_range: tuple[float, float] | None = None,
    unit: str = "deg/s",
) -> GyroAnalysis:
    """The second part of :func:`analyze_gyro`: the joint fit of the ``measures``' octave deviation
    (with the AVAR correlation of its taus, :func:`~vgyro_gui.core.allan.covariance.correlation_for`),
    each term's dominant range and a range fit over each, and the notes."""
    name, tones, octave, allan = measures.name, measures.tones, measures.octave, measures.allan
    joint = fit_joint(octave, tau_range=fit_tau_range, tones=tones)
    report(progress, 0.75)
    fitted = allan if allan.tau.size <= MAX_FIT_TAUS else octave
    segments = tuple(dominant_segments(fitted, joint, tau_min=None if joint.cut is None else joint.cut.tau_s))
    fits = tuple(fit_range(fitted, s.term, s.tau_min, s.tau_max) for s in segments)
    notes = [joint.cut.note(name, joint.tones)] if joint.cut is not None else []
    if fitted is not allan:
        notes.append(
            f"{name}: range fits on the octave taus ({allan.tau.size} taus asked for: at most "
            f"{MAX_FIT_TAUS} are fitted, their covariance costs the square of their number)"
        )
    if joint.output_filter.identified:
        tc = joint.output_filter
        notes.append(
            f"{name}: the sensor's output filter shapes the Allan deviation past the taus left out: the "
            f"model includes its tail, -3 N^2 Tc / (2 tau^2), with Tc = {tc.value:.3g} ± {tc.sigma:.2g} s"
        )
    notes += joint.tone_notes(name, unit) + joint.unresolved_notes(name)
    if fit_tau_range is not None:
        notes.append(
            f"{name}: joint fit over tau = {joint.tau[0]:.3g} to {joint.tau[-1]:.3g} s (set by hand)"
        )
    quality = joint.quality_note(name)
    if quality is not None:
        notes.append(quality)
    report(progress, 1.0)
    return GyroAnalysis(name, allan, joint, segments, fits, octave, tuple(notes))


def analyze_array(
    gyros: np.ndarray,
    rate_hz: float,
    names: Sequence[str],
    settings: AnalysisSettings = AnalysisSettings(),
    progress: ProgressCallback | None = None,
    unit: str = "deg/s",
    cores: int | None = None,
) -> RecordingAnalysis:
    """Analyse gyros sampled together: ``gyros`` (N, n) in deg/s (``unit``: the channels' unit the
    notes name) at ``rate_hz`` [Hz], on a regular grid; NaN marks missing samples (each gyro's
    statistics skip its own; the correlation uses the rows every gyro has; a detrend is fitted over
    the rows present at their own sample indices, so a gap shifts nothing). ``cores``: at most this
    many gyros analysed at once (default :func:`available_cores`; the numbers are the same)."""
    data = np.asarray(gyros, dtype=float)
    if data.ndim == 1:
        data = data[:, None]
    complete = ~np.isnan(data).any(axis=1)
    rows = int(np.count_nonzero(complete))
    if rows < MIN_SAMPLES:
        raise DataError(f"{rows} samples, the noise analysis needs at least {MIN_SAMPLES}")
    flat = [name for name, column in zip(names, data.T) if np.nanmin(column) == np.nanmax(column)]
    if flat:
        raise DataError(
            f"{', '.join(flat)}: the rate is constant over all {data.shape[0]} samples: there is no noise "
            "to fit the noise terms to (a stuck or dead channel? leave it out with --gyro-columns)"
        )
    notes = []
    if settings.detrend_order is not None:
        data = detrend_present(data, settings.detrend_order)
        notes.append(f"detrended with a polynomial of order {settings.detrend_order}: {DETREND_NOTE}")
    results, corr = _analyze_gyros(data, rate_hz, names, settings, scaled(progress, 0.0, 0.98), unit, cores)
    notes += [note for g in results for note in g.notes]
    report(progress, 1.0)
    return RecordingAnalysis(float(rate_hz), rows, results, corr, settings, tuple(notes))


#: one gyro's work arrays, in float64 columns of the record: the Allan phase and the noise identification's
#: averages, or the tone search's centred copy and its std (measured 2.0-2.1 on 1.2e7 samples, tracemalloc)
GYRO_WORK_COLUMNS = 2.1


def available_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def parallel_gyros(samples: int) -> int:
    """How many gyros of ``samples`` samples may be analysed at once within :data:`PARALLEL_WORK_BYTES`
    (at least 1): every core up to 3.2e7 samples (9 h at 1 kHz), one gyro at a time beyond, where two
    would add 0.7 GB to the peak for a minute of wall time."""
    return max(1, int(PARALLEL_WORK_BYTES // (GYRO_WORK_COLUMNS * 8 * max(1, samples))))


def _analyze_gyros(
    data: np.ndarray,
    rate_hz: float,
    names: Sequence[str],
    settings: AnalysisSettings,
    progress: ProgressCallback | None,
    unit: str,
    cores: int | None,
) -> tuple[tuple[GyroAnalysis, ...], np.ndarray]:
    """:func:`analyze_gyro` of each column of ``data`` (N, n), and the gyros' :func:`correlation_matrix`
    (``settings.correlation_detrend_order``), in threads of their own, at most one per core: numpy's and
    scipy's array work (the Allan sums, the spectra of the tone search) releases the GIL, so on 2 cores
    two gyros are analysed at once (fewer on records so long that their work arrays would not fit in
    :data:`PARALLEL_WORK_BYTES`, :func:`parallel_gyros`). The same numbers as one gyro after the other
    (each gyro's work is its own); the first gyro's failure, in the gyros' order, is raised;
    ``progress`` gets the mean of the gyros' fractions (a ``Cancelled`` from it stops every gyro).

    The correlation of the octave AVAR estimates that every gyro's joint fit needs depends on the
    record's length and rate only (:func:`~vgyro_gui.core.allan.covariance.correlation_for`: about a
    second for 8 h at 100 Hz, half a minute for 12 h at 1 kHz, computed once however many threads
    ask). It is one more part of the work, with a gyro's share of ``progress``, first: side by side,
    the pool runs it beside the gyros' measures (:func:`measure_gyro`, which do not need it), then the
    gyros' correlation matrix, then their fits (:func:`fit_gyro`, each after its measures and the AVAR
    correlation). So no thread waits for the AVAR correlation while a measure is left to do (a gyro
    analysed whole waited for it in its joint fit, a core idle for 0.4 s of 8 h x 3's analysis), and
    none computes it again. One gyro at a time, it comes first so that Cancel reaches it."""
    n = data.shape[1]
    shared = settings.fit_tau_range is None  # a fit over taus set by hand has a correlation of its own
    done = [0.0] * (n + shared)

    def part_progress(i: int) -> ProgressCallback | None:
        if progress is None:
            return None

        def sub(fraction: float) -> None:
            done[i] = fraction
            report(progress, sum(done) / len(done))

        return sub

    def measured(i: int) -> GyroMeasures:
        with single_blas_thread():  # the cores are the gyros' threads: BLAS threads would only spin
            part = scaled(part_progress(i), 0.0, 0.8)
            return measure_gyro(data[:, i], rate_hz, names[i], settings.taus, part)

    def fitted(i: int, measures: Callable[[], GyroMeasures]) -> GyroAnalysis:
        with single_blas_thread():
            return fit_gyro(measures(), scaled(part_progress(i), 0.8, 1.0), settings.fit_tau_range, unit)

    def octave_correlation() -> None:
        with single_blas_thread():
            m = tau_grid(data.shape[0], rate_hz, "octave").astype(float)
            correlation_for(m, rate_hz, part_progress(n))

    def gyro_correlation() -> np.ndarray:
        with single_blas_thread():
            return correlation_matrix(data, settings.correlation_detrend_order)  # rows every gyro has

    workers = min(n, available_cores() if cores is None else cores, parallel_gyros(data.shape[0]))
    if workers <= 1:
        if shared:
            octave_correlation()
        gyros = tuple(fitted(i, partial(measured, i)) for i in range(n))
        return gyros, gyro_correlation()
    with ThreadPoolExecutor(workers, thread_name_prefix="gyro-analysis") as pool:
        # its failure reaches the gyros' fits that wait for it, and a Cancelled their own progress
        first = [pool.submit(octave_correlation)] if shared else []
        measures = [pool.submit(measured, i) for i in range(n)]
        correlation = pool.submit(gyro_correlation)
        # queued after every measure: a fit that waits for its own holds a thread only once none is left
        fits = [pool.submit(fitted, i, measures[i].result) for i in range(n)]
        try:
            return tuple(future.result() for future in fits), correlation.result()
        finally:
            queued: list[Future[Any]] = [*first, *measures, correlation, *fits]
            for future in queued:  # after a failure: nothing more starts
                future.cancel()


def analyze_recording(
    recording: Recording,
    settings: AnalysisSettings = AnalysisSettings(),
    progress: ProgressCallback | None = None,
    cores: int | None = None,
) -> RecordingAnalysis:
    """Analyse a ``Recording``: every sample (gaps as missing samples), or with
    ``settings.segment == "longest"`` its longest gap-free segment; spikes reported, removed with
    ``settings.despike`` (see :mod:`vgyro_gui.core.gridded`). ``cores``: as :func:`analyze_array`'s.

    Raises
    ------
    DataError
        Naming the file: more gap than data, or too few samples.
    """
    prepared = prepare(recording, settings.segment, settings.despike)
    notes = [*recording.warnings, *prepared.notes]
    if prepared.quality.samples_used < MIN_SAMPLES:
        where = f"{recording.path}: " if recording.path is not None else ""
        what = {"longest": " (gap-free)", "static": " at rest"}.get(settings.segment, "")
        raise DataError(
            f"{where}{prepared.quality.samples_used} samples{what}, "
            f"the noise analysis needs at least {MIN_SAMPLES}"
        )
    thermal = thermal_analysis(prepared, recording.names, settings.temp_compensate)
    data = prepared.data if thermal is None else thermal.data
    notes += [] if thermal is None else thermal.notes
    try:
        with computing("the noise analysis"):  # a failure of the fits: one line, not a traceback
            result = analyze_array(
                data,
                prepared.recording.rate_hz,
                recording.names,
                settings,
                progress,
                data_unit(recording),
                cores,
            )
    except DataError as exc:
        if recording.path is None:
            raise
        raise DataError(f"{recording.path}: {exc}") from None
    gyros = result.gyros if thermal is None else tuple(map(_with_thermal, result.gyros, thermal.fits))
    return RecordingAnalysis(
        result.rate_hz,
        prepared.quality.samples_used,
        gyros,
        result.correlation,
        settings,
        (*notes, *result.notes),
        prepared.quality,
    )


def _with_thermal(gyro: GyroAnalysis, fit) -> GyroAnalysis:
    return replace(gyro, thermal=fit)


def analysed_gyros(
    recording: Recording, settings: AnalysisSettings = AnalysisSettings()
) -> tuple[np.ndarray, float]:
    """``(data (M, n) deg/s, rate_hz)``: the gyro samples the other deviations (MDEV, HDEV, TOTDEV)
    are computed on, as the Allan deviation of :func:`analyze_recording`: every sample on the
    regular grid with NaN for the missing ones (or the longest gap-free segment with
    ``settings.segment == "longest"``; despiked with ``settings.despike``), thermally compensated
    and detrended as ``settings`` say over the samples present."""
    prepared = prepare(recording, settings.segment, settings.despike)
    data = np.asarray(prepared.data, dtype=float)
    thermal = thermal_analysis(prepared, recording.names, True) if settings.temp_compensate else None
    if thermal is not None:  # compensated as the Allan deviation is
        data = thermal.data
    if settings.detrend_order is not None:
        data = detrend_present(data, settings.detrend_order)
    return data, float(prepared.recording.rate_hz)


def analyze_channels(
    recording: Recording,
    names: Sequence[str],
    settings: AnalysisSettings = AnalysisSettings(),
    progress: ProgressCallback | None = None,
) -> RecordingAnalysis:
    """:func:`analyze_recording` of a ``Recording``'s accelerometer channels ``names`` (m/s^2), with
    the same gap, spike and fit policy as the gyros, and a note on the mean (gravity) removed. The
    coefficients come in the gyro's units with deg read as m/s (N a velocity random walk in
    m/s/h^0.5): :data:`vgyro_gui.core.channel_kinds.ACCELEROMETER` names them and converts B to mg."""
    from vgyro_gui.core.channel_kinds import channel_recording, gravity_note

    result = analyze_recording(channel_recording(recording, names), settings, progress)
    return dataclasses.replace(result, notes=(gravity_note(recording, names), *result.notes))
