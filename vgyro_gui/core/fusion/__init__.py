"""The virtual gyroscopes.

- :mod:`.models`: the paper's conventional (Eq. 7-12) and ARMA (Eq. 20-25) state-space models and
  their covariances in the filter's units;
- :mod:`.arma`: ARMA fitting and order selection on VG1's output;
- :mod:`.terms`: the noise terms a fusion uses, estimated or given;
- :mod:`.pipeline`: ``fuse()``, the whole VG1 + VG2 run with its metrics (the CLI and the GUI both
  use it);
- :mod:`.dynamic`: the turntable check under motion;
- :mod:`.comparison` and :mod:`.comparison_job`: the outputs at equal bandwidth (issue 18), and the job
  that runs them with the gyros' Allan deviations and their dynamic RMS.

The public contracts ``conventional_model`` and ``arma_model`` are re-exported here.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.kalman (package), core.fusion (package: models, arma, terms, pipeline, dynamic, diagnosis)

Public contracts in GUIDE; details in issue 5.

core.fusion.models (the virtual gyroscopes; choices and measured effects in `docs/fusion.md`)

```python
conventional_model(rrw_cov, arw_cov, omega_var, period, *, p0=None) -> LinearGaussianModel   # Eq. 7-12
arma_model(rrw_cov, arw_cov, omega_var, period, ar, ma, sigma2, *, p0=None) -> LinearGaussianModel  # Eq.
    20-25
rrw_covariance(K_deg_h15, correlation, period) -> Q' (deg/s^2)^2   # rho K_i K_j / T, K in deg/s^1.5
arw_covariance(N_deg_rh, correlation, period, quantization_deg=None) -> R (deg/s)^2   # + 2 Q^2/T^2 diag
omega_var_from_std(omega_std_deg_s, period) -> omega_var            # (step std / T)^2
core.fusion.pipeline (the CLI and the Fusion tab both run fuse() and use its FusionResult as is)
fuse(data (N, n) deg/s, rate_hz, names=None, options=FusionOptions(), terms=None, progress=None,
     *, correlation=None, on_partial=None, on_rows=None) -> FusionResult
    # data: a regular grid; NaN row = no gyro measured (predicted over, outputs NaN), NaN cell = that
    #   gyro missing (the VGs update with the others); metrics over the samples present
    # terms: NoiseTerms (resolved with the fallbacks) or GyroTermsUsed (used as given, checked); None:
    #   estimated
    # correlation: (n, n) rho instead of the computed one (checked: symmetric, unit diagonal, PSD)
    # on_partial(PartialFusion) after each block of each filter; the filters always run in
    #   partial_blocks(N) (~16 blocks, 2,000..kalman.SEGMENT samples), so watching changes no number
    # refused up front (core.fusion.checks.check_budget) when its measured cost model,
    #   fusion_seconds(samples, gyros, options), passes FUSION_BUDGET_S (30 min): the message gives the
    #   samples that fit, or fewer gyros, or a decimation
    # on_rows(start, {"fused": (k, n), "vg1": (k,), "vg2": (k,)}) as VG2 runs (vgyro fuse --output)
FusionOptions(detrend_order=3, noise_detrend_order=None, arma_order=(2, 1), arma_method="ls",
              arma_selection="fixed"|"aic"|"bic", omega_std=None, warmup_fraction=0.1,
              quantization_in_r=True, dynamic=True, bandwidth_hz=None, compare=True, smooth=False,
              keep_outputs=True, keep_further=True, tradeoff=False)
              # core.fusion.options; bandwidth_hz excludes omega_std
FusionResult   # frozen: names, rate_hz, samples, warmup_samples, fused, mean, vg1, vg2 (N,) deg/s,
               #   single_std, mean_std, vg1_std, vg2_std, ratio, arma (ArmaFit), arma_selection,
               #   arma_scores {(p, q): AIC|BIC} (empty when fixed), omega_std (VG1's), omega_std_source,
               #   quantization_in_r, terms (GyroTermsUsed: N, K, Q, sources, B_deg_h), correlation,
               #   correlation_given, vg1_model, vg2_model,
               #   allan {name|"mean"|"vg1"|"vg2"|outputs key: AllanResult}, dynamic (DynamicCheck | None),
               #   vg1_bandwidth_hz, vg2_bandwidth_hz, vg2_omega_std, bandwidth_hz (the comparison's),
               #   outputs {"mean_lowpass"|"weighted_mean_lowpass"|"full_model"|"vg1_smoothed"|
               #   "vg2_smoothed": (N,)}, metrics {key: OutputMetrics}, comparison (Comparison | None),
               #   missing_rows, missing_cells, tradeoff (Tradeoff | None)
PartialFusion(stage "vg1"|"vg2", fused (the result's array), vg1 so far, vg2 so far | None,
              warmup_samples, rate_hz)   # read-only views; a partial's values never change later
core.fusion.terms (re-exported by core.fusion.pipeline)
estimate_terms(data, rate_hz, detrend_order=None, progress=None, names=None) -> tuple[NoiseTerms, ...]
    # DataError naming the gyro when its rate is constant
resolve_terms(names, terms) -> tuple[GyroTermsUsed, ...]; checked_terms(names, NoiseTerms|GyroTermsUsed)
core.fusion.bandwidth / comparison / full_model / metrics / channels / tradeoff (issue 18)
omega_std_for_bandwidth(build(omega_std) -> model, hz, rate_hz) -> (omega_std, bandwidth_hz)  # root find
LowPass(hz, rate_hz).update(block) / .response(f, rate) / .alpha; lowpass_alpha(hz, rate_hz)  # 1st order
inverse_variance_weights(R) -> (n,) sum 1
build_comparison(hz, rate_hz, Q', R, R_white, rho, gauss_markov) -> Comparison (.channels(), .to_dict())
gauss_markov_fit(name, B_deg_h, tau_floor_s) -> GaussMarkovState(sigma deg/s, tc_s); gm_adev(tau, s, tc)
full_model(Q', R, omega_var, period, states, rho) -> LinearGaussianModel  # [b, g, omega]
run_comparison_job(ComparisonJob(...), progress) -> ComparisonOutputs  # gyros' Allan, comparison, dynamic
    RMS
frequency_responses(result, freqs_hz) -> {key: |H(f)|}
OutputMetrics(std, arw_deg_rh, arw_tau_s, bi_deg_h, bi_tau_s, bandwidth_hz, dynamic_rms,
    independent_samples).to_dict()
    # .std_rel_error = 1/sqrt(2(N_eff-1)), N_eff = independent_samples(present, rate, f_c) = 2 pi f_c T
    # (all samples unfiltered); .doubtful beyond DOUBTFUL_STD_ERROR = 0.1 (diagnosis: "the record is short")
KalmanChannel(model, twin=None) / MeanChannel(weights, lowpass, twin=None): .update(block (k, n)) -> (k,);
    run_channel(c, data); Twin(record (T, n)).output (T,): a record run beside from the first row
    (the dynamic check's turntable run: Comparison.channels(twin_record), fuse's VG1/VG2 passes)
tradeoff_sweep(result, data, progress=None) -> Tradeoff(bandwidths_hz, std {key: (k,)}, samples,
    unreachable_hz, doubtful_hz)
GyroTermsUsed(name, N_deg_rh, K_deg_h15, Q_deg, sources, B_deg_h, fit_rejected)  # fit_rejected: from a
    rejected joint fit
core.fusion.arma: fit_arma(x, order, method, progress=None); x may hold NaN (gaps); LS on at most
#   LS_MAX_SAMPLES (16 evenly spaced blocks, bounded_sample), MLE on at most MLE_MAX_SAMPLES
#   (MLE_FALLBACK_SAMPLES as the fallback), progress per likelihood evaluation, Cancelled stops it;
#   an LS fit not stationary/invertible: reflect_roots(poly) -> (poly, moduli moved), kept (method "ls")
#   unless a likelihood-ratio test (REFLECTION_SIGNIFICANCE) rejects it, then the MLE from it
core.fusion.dynamic / core.simulation.paper_array
DynamicCheck(names, single_rms, mean_rms, vg1_rms, vg2_rms, profile, samples, warmup_samples, trace,
             extra_rms={key: rms}).to_dict()   # over the first DYNAMIC_MAX_SAMPLES samples
dynamic_check(static, rate_hz, names, vg1_model, vg2_model, warmup, progress=None, extra=None)
turntable_run(static, rate_hz) -> TurntableRun(truth, z); dynamic_result(run, rate_hz, names, vg1, vg2,
    warmup, extra) -> DynamicCheck (from twins' outputs); twin_rms(run, outputs, warmup) -> {key: rms}
DynamicTrace(t, truth, mean, vg1, vg2)   # the first turntable cycle after the warm-up, for plots
simulate_paper_array(samples, seed=None, rate_hz=100.0, residual_sigma2=PAPER_SIGMA2) -> (samples, 3) deg/s
turntable_profile(samples, rate_hz) -> (samples,) true rate deg/s
```
State order: omega is the last state of both models (`result.x[:, -1]`); VG2's output is omega alone.
`samples_needed(options)` is the fewest samples `fuse` accepts: the ARMA fit of VG1 after the warm-up
needs `arma.arma_samples_needed(p, q)` = 10 (20 + p + q) for the fixed order, or for (3, 2) with
"aic"/"bic"; `MIN_SAMPLES` (256) is that for the default options, the check `fusion_input` applies.
`vgyro fuse --json` is built by `vgyro_gui.io.results.fusion_to_json(result)` (keys added by issue 18:
`vg1/vg2.bandwidth_hz`, `vg1/vg2.omega_std`, `bandwidth_hz`, `comparison`, `outputs`, `gaps`).
`io.recording_stream.RecordingStream(path, names, comments, rate_hz).write(t, columns) / .close() /
.abort()`: a recording written block by block (CSV/TSV streamed, .npz on close; gap rows skipped).
GUI (gui/fusion): `bandwidth_field.BandwidthField` (the "Bandwidth (Hz)" entry linked to the omega step),
`bandwidth_plots.ResponsePage` / `TradeoffPage` (the "Response" and "Trade-off" pages of FusionPlots),
`comparison_table.ComparisonTable` (the "At equal bandwidth" table under the results).
"""

from vgyro_gui.core.fusion.models import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)

__all__ = ["arma_model", "arw_covariance", "conventional_model", "omega_var_from_std", "rrw_covariance"]
