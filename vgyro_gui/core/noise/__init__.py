"""IEEE Std 952 noise terms: their definitions and units (:mod:`.terms`), the joint fit (:mod:`.fit`;
its model with the sensor's output-filter tail and its result in :mod:`.joint_model`) and the range
fit (:mod:`.range_fit`) on the Allan variance, whether a model describes the curve and the sensor's
bandwidth (:mod:`.quality`), and the tau ranges where each term's slope holds (:mod:`.segments`,
with the one tau-range type :class:`~.segments.TauRange`).

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.noise (terms, fit, segments, seeding), core.correlation, core.analysis

```python
core.noise.terms
TERMS = ("quantization", "angle_random_walk", "bias_instability", "rate_random_walk", "rate_ramp")
TERM_INFO[name] -> Term(name, symbol, slope, unit, to_customary, alpha, avar_scale, read_tau_s, read_factor)
Coefficient(value, sigma, upper_bound, unit)           # value/sigma None = not identified (upper_bound:
    2-sigma)
NoiseTerms(quantization, angle_random_walk, bias_instability, rate_random_walk, rate_ramp)  # ["name"],
    .to_dict()
core.noise.fit (allan needs confidence=True; the joint fit expects the octave grid)
fit_joint(allan, *, tau_range=None, auto_bandwidth=True) -> JointFit   # core.noise.joint_model.JointFit
    # .terms, .coef2 (6: the five terms + the filter tail F, s-units), .coef2_sigma, .tau (taus fitted),
    # .chi2, .dof, .p_value, .rejected (p < quality.P_REJECT = 0.001), .scale (sigma factor),
    # .residual_z, .log_sigma, .in_band (99.9 % band), .claimed_tau (longest in-band run),
    # .curve_band() -> (lo, hi), .cut (BandwidthCut | None), .tau_range (set by hand), .dropped,
    # .output_filter (Coefficient, Tc in s), .quality_note(name) -> "NAME: poor fit: ..." | None,
    # .model_adev(tau) (NaN where the filter tail makes it <= 0), .contributions(tau),
    #   .filter_reduction(tau)
fit_range(allan, term, tau_min, tau_max) -> RangeFit   # core.noise.range_fit (re-exported by fit):
    # .coefficient (sigma scaled by sqrt(chi2/dof) when rejected), .level, .chi2, .dof, .p_value,
    # .rejected, .line_tau, .line_adev
core.noise.resolved: B_EVIDENCE_CHI2 (9.55), resolved(fit): B kept only when its likelihood ratio
#   against white noise in its place passes (JointFit.b_evidence, .b_rival_gain, .unresolved)
core.noise.quality: P_REJECT, Z_BAND, Z_SLOPE, DETECTION_CHI2, p_value, dispersion, bandwidth_cut(allan),
#   BandwidthCut
#   (first, tau_s, reason, .note(name)); the policy (slope test, sequential cut) is its docstring
core.noise.segments (TauRange is the one tau-range type: suggestions, the Allan tab's ranges, sessions)
suggest_segments(allan, tau_min=None) -> list[TauRange]   # only pairs from tau_min (the bandwidth cut)
core.allan_covariance: AvarCorrelation(m, rate_hz).matrix(coef2) / .pure_term(name); correlation_for
    (cached); m: positive integers (else ValueError)
"""
