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

Run: .venv/bin/python tests/benchmarks/bench_noise_fit.py [SEEDS] [--range-only]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.noise.fit import fit_joint, fit_range
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array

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


def main() -> None:
    numbers = [a for a in sys.argv[1:] if a.isdigit()]
    seeds = int(numbers[0]) if numbers else 20
    print("terms:", ", ".join(TERMS))
    if "--range-only" not in sys.argv:
        joint_study(seeds)
        identification_checks(max(1, seeds // 2))
    range_study(seeds)


if __name__ == "__main__":
    main()
