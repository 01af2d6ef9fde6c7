"""Accuracy and calibration of the noise-term fits over simulated seeds (a script, not a test).

Part 1: 2-hour, 100 Hz, 3-gyro recordings at the paper's Table 1 levels (PAPER_PRESET), SEEDS seeds:
the joint fit's error distribution per term and how often the truth lies within 2 reported sigmas,
for the GLS fit (correlation between taus) and for the naive weighted fit that treats the taus as
independent (the reference it improves on), with the time per fit of each.

Then the terms identified on pure white noise, white noise + rate random walk, and flicker alone
(false detections), SEEDS / 2 records each.

Part 2: the range fit (N on white noise; K on rate random walk over the last three octave points, as
on the 180 s sample recording; K on the paper's first gyro): coverage of its 2-sigma interval with
the correlation between taus and naive, its bias, and how often its line lies within the points.

Part 3 (issue 12): real sensor effects, 2 h at 100 Hz, the paper's N, B, K without Q: a 10 Hz
one-pole output filter, a 4-sample moving average, a 20 Hz filter with Markov noise (sigma 0.02 deg/s,
Tc 0.05 s), each with ADC rounding to 0.02 deg/s. The truth for N is the white-noise level the
recording has past the filter: N^2 + LSB^2 / (12 rate) (+ 2 sigma^2 Tc for the Markov noise, white
well past Tc). Per term: identified, error, and how often the truth lies within 1 and 2 reported
sigmas; how often the fit is rejected, where the bandwidth cut falls. On the presets: how often
anything is cut or the output filter is "found" (it should not be). Model rejection: the paper
preset plus a Markov bump (sigma 0.006 deg/s, Tc 20 s) the model has no term for: rejected fits,
and identified terms whose own curve rises above the measured curve's 99.9 % band in the fitted range.

Run: .venv/bin/python tests/benchmarks/bench_noise_fit.py [SEEDS] [--range-only | --effects-only]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.noise.fit import fit_joint, fit_range
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects

RATE_HZ = 100.0
SAMPLES = 720_000
TRUTH_FIELDS = {
    "quantization": "Q",
    "angle_random_walk": "N",
    "bias_instability": "B",
    "rate_random_walk": "K",
}


def joint_study(seeds: int) -> None:
    rows = {label: {name: [] for name in TRUTH_FIELDS} for label in ("gls", "naive")}
    times = {"gls": 0.0, "naive": 0.0}
    false_r = {"gls": 0, "naive": 0}
    fits = 0
    t_sim = t_allan = 0.0
    mean_z, max_z = [], []  # does the GLS model curve follow the points? (log residuals in sigmas)
    for seed in range(seeds):
        t0 = time.perf_counter()
        data = simulate_array(PAPER_PRESET, SAMPLES, RATE_HZ, seed=seed)
        t_sim += time.perf_counter() - t0
        for g, truth in enumerate(PAPER_PRESET):
            t0 = time.perf_counter()
            allan = allan_deviation(data[:, g], RATE_HZ, taus="octave")
            t_allan += time.perf_counter() - t0
            fits += 1
            for label, correlated in (("gls", True), ("naive", False)):
                t0 = time.perf_counter()
                fit = fit_joint(allan, correlated=correlated)
                times[label] += time.perf_counter() - t0
                false_r[label] += fit.terms.rate_ramp.identified
                if correlated:
                    ln_model = np.log(fit.model_adev(allan.tau))
                    z = (np.log(allan.adev) + 1 / (2 * allan.edf) - ln_model) * np.sqrt(2 * allan.edf)
                    mean_z.append(z.mean())
                    max_z.append(np.abs(z).max())
                for name, field in TRUTH_FIELDS.items():
                    c = fit.terms[name]
                    true = getattr(truth, field)
                    if c.identified:
                        rows[label][name].append(
                            ((c.value - true) / true, abs(c.value - true) <= 2 * c.sigma)
                        )
                    else:
                        rows[label][name].append(
                            (np.nan, c.upper_bound is not None and c.upper_bound >= true)
                        )
    print(
        f"{seeds} seeds x 3 gyros, 2 h at 100 Hz: simulate {t_sim / seeds:.2f} s/seed, "
        f"allan_deviation {t_allan / fits:.2f} s/gyro"
    )
    for label in ("gls", "naive"):
        print(
            f"\njoint fit ({label}): {times[label] / fits:.3f} s per fit; rate ramp (truth 0) "
            f"reported as identified in {false_r[label]}/{fits}"
        )
        print(
            f"{'term':18s} {'identified':>10s} {'median|err|':>11s} {'p90|err|':>9s} {'max|err|':>9s} "
            f"{'bias':>7s} {'in 2 sigma':>10s}"
        )
        for name in TRUTH_FIELDS:
            err = np.array([e for e, _ in rows[label][name]])
            inside = np.array([i for _, i in rows[label][name]])
            ident = np.isfinite(err)
            e = np.abs(err[ident])
            print(
                f"{name:18s} {ident.sum():4d}/{len(err):<5d} {np.median(e):11.1%}"
                f" {np.percentile(e, 90):9.1%} "
                f"{e.max():9.1%} {np.mean(err[ident]):+7.1%} {inside[ident].mean():10.0%}"
                + (
                    f"  (not identified: truth <= upper bound in {inside[~ident].sum()}/{(~ident).sum()})"
                    if (~ident).any()
                    else ""
                )
            )
    print(
        f"\nGLS model against the points, z = log residual / its sigma: mean z over a fit "
        f"median {np.median(mean_z):+.2f}, worst {max(mean_z, key=abs):+.2f}; max |z| per fit median "
        f"{np.median(max_z):.2f}, worst {max(max_z):.2f}"
    )
    ratio = times["gls"] / times["naive"]
    print(f"\nGLS / naive time per fit: {ratio:.1f}x")


def identification_checks(runs: int) -> None:
    """Terms the joint fit identifies on single noise types (false detections), ``runs`` records each."""
    cases = {
        "white noise (N 0.3)": GyroNoise(N=0.3),
        "white + rate random walk (N 0.3, K 60)": GyroNoise(N=0.3, K=60.0),
        "flicker only (B 9)": GyroNoise(B=9.0),
    }
    print(f"\njoint fit on single noise types, 2 h at 100 Hz, {runs} records each: terms identified")
    for label, noise in cases.items():
        counts = dict.fromkeys(TERMS, 0)
        for seed in range(runs):
            data = simulate_array([noise], SAMPLES, RATE_HZ, seed=500 + seed)[:, 0]
            fit = fit_joint(allan_deviation(data, RATE_HZ, taus="octave"))
            for name in TERMS:
                counts[name] += fit.terms[name].identified
        print(f"  {label}: " + ", ".join(f"{TERM_INFO[n].symbol} {counts[n]}/{runs}" for n in TERMS))


def range_case(label: str, noise: GyroNoise, term: str, truth: float, samples: int, span, runs: int) -> None:
    """Coverage of the range fit's 2-sigma interval over ``runs`` simulated records, and whether its
    line lies within the points (their implied coefficients, bias-corrected as the fit corrects them)."""
    hits = {True: 0, False: 0}
    within = 0
    errors = []
    for seed in range(runs):
        data = simulate_array([noise], samples, RATE_HZ, seed=1000 + seed)[:, 0]
        allan = allan_deviation(data, RATE_HZ, taus="octave")
        lo, hi = span(allan.tau)
        for correlated in (False, True):  # c: the correlated fit's, the one the GUI shows
            c = fit_range(allan, term, lo, hi, correlated=correlated).coefficient
            hits[correlated] += abs(c.value - truth) <= 2 * c.sigma
        errors.append(c.value / truth - 1.0)
        inside = (allan.tau >= lo) & (allan.tau <= hi)
        implied = [
            TERM_INFO[term].coefficient_from_line(a * np.exp(1 / (2 * e)) / t ** TERM_INFO[term].slope)
            for a, e, t in zip(allan.adev[inside], allan.edf[inside], allan.tau[inside])
        ]
        within += min(implied) * (1 - 1e-9) <= c.value <= max(implied) * (1 + 1e-9)
    errors = np.array(errors)
    print(
        f"  {label}: truth within 2 sigma: correlated {hits[True]}/{runs}, naive {hits[False]}/{runs}; "
        f"bias {np.mean(errors):+.1%}, rms error {np.sqrt(np.mean(errors**2)):.1%}; "
        f"line within the points' span {within}/{runs}"
    )


def range_study(seeds: int) -> None:
    runs = 10 * seeds
    print(f"\nrange fits ({runs} simulated records each):")
    range_case(
        "N on white noise, 200,000 samples, tau 0.1 s .. T/8",
        GyroNoise(N=0.33),
        "angle_random_walk",
        0.33,
        200_000,
        lambda tau: (0.1, 200_000 / RATE_HZ / 8),
        runs,
    )
    # the sample recording's case: 180 s, K over the last three octave points (10 to 41 s)
    range_case(
        "K on rate random walk, 18,000 samples, last 3 octave points",
        GyroNoise(K=250.0),
        "rate_random_walk",
        250.0,
        18_000,
        lambda tau: (tau[-3], tau[-1]),
        runs,
    )


LSB = 0.02
EFFECT_CASES = {
    "10 Hz one-pole + LSB 0.02": (SensorEffects(lowpass_hz=10.0, lsb=LSB), 0.0),
    "4-sample moving average + LSB 0.02": (SensorEffects(moving_average=4, lsb=LSB), 0.0),
    "20 Hz one-pole + Markov (0.02 deg/s, 0.05 s) + LSB 0.02": (
        SensorEffects(lowpass_hz=20.0, lsb=LSB, markov_sigma=0.02, markov_tau_s=0.05),
        2.0 * 0.02**2 * 0.05,
    ),
}


def effect_truth(noise: GyroNoise, extra_white: float) -> dict[str, float]:
    """N, B, K the band-limited recording should give: N with the rounding's (and Markov's) white level."""
    n2 = (noise.N / 60.0) ** 2 + LSB**2 / (12.0 * RATE_HZ) + extra_white  # deg^2/s
    return {"angle_random_walk": np.sqrt(n2) * 60.0, "bias_instability": noise.B, "rate_random_walk": noise.K}


def effects_study(seeds: int) -> None:
    gyros = [GyroNoise(N=g.N, B=g.B, K=g.K) for g in PAPER_PRESET]
    print(f"\nreal sensor effects ({seeds} seeds x 3 gyros, 2 h at 100 Hz, paper N, B, K without Q):")
    for label, (effects, extra) in EFFECT_CASES.items():
        rows = {name: [] for name in ("angle_random_walk", "bias_instability", "rate_random_walk")}
        rejected, cuts, times = 0, [], []
        for seed in range(seeds):
            data = simulate_array(gyros, SAMPLES, RATE_HZ, seed=2000 + seed, effects=effects)
            for g, noise in enumerate(gyros):
                allan = allan_deviation(data[:, g], RATE_HZ, taus="octave")
                t0 = time.perf_counter()
                fit = fit_joint(allan)
                times.append(time.perf_counter() - t0)
                rejected += fit.rejected
                cuts.append(fit.tau[0])
                for name, true in effect_truth(noise, extra).items():
                    c = fit.terms[name]
                    if c.identified:
                        z = abs(c.value - true) / c.sigma
                        rows[name].append(((c.value - true) / true, z <= 1.0, z <= 2.0))
                    else:
                        rows[name].append(
                            (np.nan, False, c.upper_bound is not None and c.upper_bound >= true)
                        )
        fits = 3 * seeds
        print(
            f"  {label}: rejected {rejected}/{fits}; fitted from tau = {np.median(cuts):.3g} s (median, "
            f"range {min(cuts):.3g}..{max(cuts):.3g}); {np.mean(times):.2f} s per fit"
        )
        for name, values in rows.items():
            err = np.array([e for e, _, _ in values])
            ident = np.isfinite(err)
            one = np.array([a for _, a, _ in values])[ident]
            two = np.array([b for _, _, b in values])[ident]
            e = np.abs(err[ident])
            print(
                f"    {name:18s} identified {ident.sum():3d}/{fits}  median|err| {np.median(e):6.1%}  "
                f"p90 {np.percentile(e, 90):6.1%}  max {e.max():6.1%}  bias {np.mean(err[ident]):+6.1%}  "
                f"in 1 sigma {one.mean():4.0%}  in 2 sigma {two.mean():4.0%}"
            )


def preset_cut_check(seeds: int) -> None:
    """On the simulator's presets nothing is cut and no output filter is found."""
    cut = filt = rejected = 0
    for seed in range(seeds):
        data = simulate_array(PAPER_PRESET, SAMPLES, RATE_HZ, seed=seed)
        for g in range(3):
            fit = fit_joint(allan_deviation(data[:, g], RATE_HZ, taus="octave"))
            cut += fit.cut is not None
            filt += fit.output_filter.identified
            rejected += fit.rejected
    print(
        f"\npaper preset, {seeds} seeds x 3 gyros: bandwidth cut in {cut}/{3 * seeds}, output filter "
        f"identified in {filt}/{3 * seeds}, fit rejected in {rejected}/{3 * seeds}"
    )


def rejection_study(seeds: int) -> None:
    """The paper preset plus a Markov bump the model has no term for."""
    effects = SensorEffects(markov_sigma=0.006, markov_tau_s=20.0)
    rejected = noted = missing = 0
    for seed in range(seeds):
        data = simulate_array(PAPER_PRESET, SAMPLES, RATE_HZ, seed=3000 + seed, effects=effects)
        for g in range(3):
            allan = allan_deviation(data[:, g], RATE_HZ, taus="octave")
            fit = fit_joint(allan)
            rejected += fit.rejected
            noted += fit.quality_note("g") is not None and "poor fit" in fit.quality_note("g")
            lo, hi = fit.claimed_tau
            inside = (fit.tau >= lo) & (fit.tau <= hi)
            upper = fit.curve_band()[1][inside]
            for name, adev in fit.contributions(fit.tau[inside]).items():
                missing += fit.terms[name].identified and bool(np.any(adev > upper))
    print(
        f"\nmodel rejection (paper preset + Markov 0.006 deg/s, Tc 20 s), {seeds} seeds x 3 gyros: rejected "
        f"{rejected}/{3 * seeds}, 'poor fit' note {noted}/{3 * seeds}; identified terms rising above the "
        f"curve's 99.9 % band: {missing}"
    )


def main() -> None:
    numbers = [a for a in sys.argv[1:] if a.isdigit()]
    seeds = int(numbers[0]) if numbers else 20
    print("terms:", ", ".join(TERMS))
    if "--effects-only" not in sys.argv:
        if "--range-only" not in sys.argv:
            joint_study(seeds)
            identification_checks(max(1, seeds // 2))
        range_study(seeds)
        if "--range-only" in sys.argv:
            return
    effects_study(max(1, seeds // 2))
    preset_cut_check(max(1, seeds // 2))
    rejection_study(max(1, seeds // 4))


if __name__ == "__main__":
    main()
