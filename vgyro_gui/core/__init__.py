"""The analysis: numpy, scipy and statsmodels only. No Qt, no file or device I/O.

Subpackages by topic:

- :mod:`.allan`: the Allan deviation, noise identification, confidence bounds, AVAR covariance;
- :mod:`.noise`: the IEEE Std 952 terms, their fits and tau ranges;
- :mod:`.kalman`: linear Gaussian models and the Kalman filter;
- :mod:`.fusion`: the virtual gyroscopes (models, ARMA, pipeline, dynamic check);
- :mod:`.simulation`: simulated gyros and the paper's data;
- :mod:`.array`: array boards of several IMUs (axis maps, fusion and summary per board axis);

and, at this level, :mod:`.preprocess` (units, detrending), :mod:`.correlation`, :mod:`.analysis`
(the per-recording analysis that the CLI and the GUI share; the fusion's is
:mod:`.fusion.recording_input`), :mod:`.recording` (the :class:`~.recording.Recording`, its gaps
and clock: core's data types, which :mod:`vgyro_gui.io` builds), :mod:`.channel_kinds` (gyro,
accelerometer and temperature channels: their IEEE names and units) :mod:`.characterisation` (the record's
facts and each gyro's flags that the batch summary and the report print), :mod:`.palette` (the gyros'
colours, Qt-free) and :mod:`.progress`.

The names below are the curated public API, importable as ``from vgyro_gui.core import X``. They are
loaded on first use, so ``import vgyro_gui.core.progress`` stays cheap.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.correlation
correlation_matrix(data, detrend_order=3) -> ndarray (n, n)
covariance_from_correlation(scales, rho) -> rho_ij c_i c_j
arw_covariance_per_sample(N_deg_per_sqrt_h, rate_hz, rho), rrw_covariance_per_step(K_deg_per_h15, rate_hz,
    rho)  # (deg/s)^2
core.analysis (CLI and Allan tab)
AnalysisSettings(taus="octave", detrend_order=None, correlation_detrend_order=3, fit_tau_range=None,
                 segment="all", despike=False)
analyze_gyro(rate_deg_s, rate_hz, name, taus="octave", progress=None, fit_tau_range=None)
    -> GyroAnalysis(name, allan, joint, segments, range_fits, octave, notes)   # notes: cut, filter, poor
        fit
    = fit_gyro(measure_gyro(rate_deg_s, rate_hz, name, taus) -> GyroMeasures(name, tones, octave, allan),
               progress=None, fit_tau_range=None)   # the measures need no AVAR correlation, the fits do
analyze_array(gyros, rate_hz, names, settings, progress=None, unit="deg/s", cores=None) -> RecordingAnalysis
analyze_recording(recording, settings, progress=None, cores=None) -> RecordingAnalysis(rate_hz, samples,
    gyros, correlation, settings, notes, quality)   # cores: gyros at once (default: every core)
# core.analysis_process
AnalysisProcess().analyse(recording, settings, progress=None, cores=None)   # the same, in a child process
    # at nice 19 in SCHED_IDLE (the live analyses); .shutdown()
# core.fusion.recording_input
fusion_input(recording, samples=None, *, segment="all", despike=False) -> FusionInput(data, t, names,
    rate_hz, path, note, warnings, quality, at_rest)  # .samples
    # the recording -> fusion policy (>= 2 gyros, NaN grid or longest segment, MIN_SAMPLES, first
    #   `samples`); DataError naming the file
fuse_input(given, options=None, terms=None, progress=None, *, correlation=None, on_partial=None) ->
    FusionResult
fuse_recording(recording, options=None, terms=None, progress=None, *, samples=None, segment="all",
    despike=False) -> FusionResult
core.noise.seeding: seeded_ranges(gyro) -> ({term: TauRange}, {term: RangeFit}); best_suggestions(gyro)
core.fusion.diagnosis: diagnosis(result, units="deg/s") -> [sentences];
#   why_text(result, units="deg/s") -> "Why: ..." | ""   (rates in the display unit units)
core.gridded: the gap and spike policy of analyze_recording and fusion_input
prepare(recording, segment="all"|"longest"|"static", despike=False) -> Prepared(t, data, recording, quality,
    notes, moving)
DataQuality(segment, samples_used, span_samples, gaps, missing, longest_gap, rate_hz, spikes, despiked,
    clock, ..., stuck)
    .summary() (the text line), .to_dict() (JSON key "data_quality"; "stuck_runs", "rails",
        "constant_gyros"), .spike_count
spikes_of(recording), stuck_of(recording)   # found once per recording (the analysis, the fusion and the
    deviations ask); stuck_at_rest_of(recording): outside its motion (segment "static" analyses that, and
    its spikes at rest only: what lies in the motion is left out with it)
core.spikes
find_spikes(data (N,) or (N, n)) -> Spikes(rows, gyros, deviations, threshold)   # .count, .mask(shape),
    .note(t, names, removed), .only(rows mask)
core.stuck: samples sent but not measured, reported (note with "stuck" / "clipped"), kept
find_stuck(data (N, n), rows=None) -> StuckSamples(runs: StuckRun(gyro, start, length, value), rails:
    Rail(gyro, value, samples), constant)  # .count, .note(t, names) (the rails at one value: one clause)
    # a run of L equal samples is stuck where its value's other runs make it a one-in-10^6 (geometric
    # runs, p_v = share of those runs of 2 or more); a rail: the extreme value holds >= 0.1 % (and 10)
    # of the samples and > 2x the next value inward
```
Gap policy: `AnalysisSettings(segment="all", despike=False)`; "all" puts the recording on its grid
(NaN where missing) and every statistic skips the missing samples (each gyro its own; the
correlation uses the rows every gyro has; a detrend fits the present rows); under 50 % present over
the span is a `DataError` ("more gap than data"); "longest" is the older longest-gap-free-segment
behaviour. `samples` = samples used. Spikes are always looked for and reported in a note with the
word "spike" (count, largest, times); `despike` turns them into NaN cells of their gyro. Spike
rule (k = 5 robust sigmas off the median of the 10 neighbours, + one quantum): `core/spikes.py`
(the neighbour median by a network of minima and maxima, the recording's median by a bracketed
partition: the same numbers as rank filters and `np.median`, ~5x faster; `bench_spikes.py`).
`fusion_input(recording, samples=None, *, segment="all", despike=False)` hands the same NaN grid to
`fuse()` (`FusionInput.quality`), which predicts over the NaN rows (`core.kalman`).

```python
analysed_gyros(recording, settings) -> (data (M, n) deg/s, rate_hz)   # what analyze_recording analyses: NaN
    grid (or the longest segment), despiked and detrended per settings
analyze_channels(recording, names, settings, progress=None) -> RecordingAnalysis   # aux channels (acc*)
```
`vgyro analyze FILE [--topic T] [--deviation adev|mdev|hdev|totdev] [--csv C.csv] [--allan-csv A.csv]
[--kalibr imu.yaml [--gyro NAME] [--accel-noise-density X --accel-random-walk Y]]`: the exports are
written beside the usual output (`note: wrote ...` on stderr); `--deviation` replaces the Allan
deviation in the table and adds `gyros[].deviation` {kind, tau_s, value, lo, hi, n, alpha, edf} to
the JSON; the noise fit always stays on AVAR. `vgyro fuse` and `vgyro gui` take `--topic` too.
`vgyro analyze` and `vgyro fuse` take `--display-units deg/s|deg/h|rad/s` (alias `--plot-units`,
default deg/s: output unchanged): the printed text in that unit, the coefficients (and fuse's ARW and
BI levels) in SI with rad/s (`core.display_units`: N deg/h^0.5 x (pi/180)/60 -> rad/s^0.5, B deg/h x
(pi/180)/3600 -> rad/s, K deg/h^1.5 x (pi/180)/3600^1.5 -> rad/s^1.5, R deg/h^2 x (pi/180)/3600^2 ->
rad/s^2, Q deg x pi/180 -> rad); `--json` keeps its documented units.
Fewer than 100 samples: `DataError`. The joint fit is generalised least squares in log space with the
correlation between overlapping estimates at different taus (see `core/allan/covariance.py`) and the EDF
of the fitted noise mix; every subset of terms (rate ramp only with rate random walk) is fitted under the
full model's covariance and the one minimising chi2 + 4 per term is kept; a term left out gets a profile
upper bound (chi-square +4). A rejected fit (p < 0.001) scales the sigmas by sqrt(chi2/dof), the
detection and bound thresholds by chi2/dof, and leaves out a term whose own curve rises above the
curve's 99.9 % band where the model does (if the model without it leaves the band at fewer points).
`vgyro analyze --tau-range MIN:MAX` sets the joint fit's taus. JSON (`io.results.joint_fit_json`):
`joint_fit` gains `model_adev`, `p_value`, `p_reject`, `rejected`, `sigma_scale`, `in_band`,
`described_tau_s`, `bandwidth_cut_tau_s`, `tau_range_set_s`, `terms_left_out`; `coefficients` gains
`output_filter_time_constant` (s); `range_fits[]` gain `dof`, `p_value`, `rejected`;
`settings.fit_tau_range_s`. `io.results.read_analysis(path) -> SavedAnalysis(gyros, rate_hz, samples)`.
"""

from __future__ import annotations

import importlib

_PUBLIC = {
    "allan_deviation": "vgyro_gui.core.allan",
    "AllanResult": "vgyro_gui.core.allan",
    "tau_grid": "vgyro_gui.core.allan",
    "TERMS": "vgyro_gui.core.noise.terms",
    "NoiseTerms": "vgyro_gui.core.noise.terms",
    "Coefficient": "vgyro_gui.core.noise.terms",
    "TauRange": "vgyro_gui.core.noise.segments",
    "fit_joint": "vgyro_gui.core.noise.fit",
    "fit_range": "vgyro_gui.core.noise.fit",
    "AnalysisSettings": "vgyro_gui.core.analysis",
    "analyze_recording": "vgyro_gui.core.analysis",
    "analyze_array": "vgyro_gui.core.analysis",
    "fuse_recording": "vgyro_gui.core.fusion.recording_input",
    "analyze_channels": "vgyro_gui.core.analysis",
    "ACCELEROMETER": "vgyro_gui.core.channel_kinds",
    "LinearGaussianModel": "vgyro_gui.core.kalman",
    "run_filter": "vgyro_gui.core.kalman",
    "StreamingFilter": "vgyro_gui.core.kalman",
    "conventional_model": "vgyro_gui.core.fusion",
    "arma_model": "vgyro_gui.core.fusion",
    "fuse": "vgyro_gui.core.fusion.pipeline",
    "FusionOptions": "vgyro_gui.core.fusion.pipeline",
    "FusionResult": "vgyro_gui.core.fusion.pipeline",
    "GyroNoise": "vgyro_gui.core.simulation.gyro_array",
    "simulate_array": "vgyro_gui.core.simulation.gyro_array",
    "correlation_matrix": "vgyro_gui.core.correlation",
    "detrend": "vgyro_gui.core.preprocess",
    "Cancelled": "vgyro_gui.core.progress",
    "Recording": "vgyro_gui.core.recording",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> object:
    if name not in _PUBLIC:
        raise AttributeError(f"module 'vgyro_gui.core' has no attribute {name!r}")
    return getattr(importlib.import_module(_PUBLIC[name]), name)


def __dir__() -> list[str]:
    return __all__
