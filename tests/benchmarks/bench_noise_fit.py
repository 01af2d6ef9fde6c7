"""Accuracy and calibration of the noise-term fits over simulated seeds (a script, not a test).

Part 1: 2-hour, 100 Hz, 3-gyro recordings at the paper's Table 1 levels (PAPER_PRESET), SEEDS seeds:
the joint fit's error distribution per term and how often the truth lies within 2 reported sigmas,
for the GLS fit (correlation between taus) and for the naive weighted fit that treats the taus as
independent (the reference it improves on), with the time per fit of each.

Part 2: the range fit on pure white rate noise (N only) over the octave taus from 0.1 s to 1/8 of the
record: coverage of its 2-sigma interval, correlated versus naive.

Run: .venv/bin/python tests/benchmarks/bench_noise_fit.py [SEEDS]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from vgyro_gui.core.allan import allan_deviation
from vgyro_gui.core.noise_fit import fit_joint, fit_range
from vgyro_gui.core.noise_terms import TERMS
from vgyro_gui.core.simulate import PAPER_PRESET, GyroNoise, simulate_array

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
    ratio = times["gls"] / times["naive"]
    print(f"\nGLS / naive time per fit: {ratio:.1f}x")


def range_study(seeds: int) -> None:
    n_true = 0.33
    samples = 200_000
    hits = {True: 0, False: 0}
    ratio = []
    for seed in range(seeds):
        data = simulate_array([GyroNoise(N=n_true)], samples, RATE_HZ, seed=1000 + seed)[:, 0]
        allan = allan_deviation(data, RATE_HZ, taus="octave")
        for correlated in (True, False):
            c = fit_range(
                allan, "angle_random_walk", 0.1, samples / RATE_HZ / 8, correlated=correlated
            ).coefficient
            hits[correlated] += abs(c.value - n_true) <= 2 * c.sigma
        ratio.append(
            fit_range(allan, "angle_random_walk", 0.1, samples / RATE_HZ / 8).coefficient.sigma
            / fit_range(
                allan, "angle_random_walk", 0.1, samples / RATE_HZ / 8, correlated=False
            ).coefficient.sigma
        )
    print(f"\nrange fit of N on pure white noise ({seeds} seeds, {samples} samples, tau 0.1 s .. T/8):")
    print(
        f"  truth within 2 sigma: correlated {hits[True]}/{seeds}, naive {hits[False]}/{seeds}; "
        f"sigma correlated / naive = {np.mean(ratio):.2f}"
    )


def main() -> None:
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    print("terms:", ", ".join(TERMS))
    joint_study(seeds)
    range_study(seeds)


if __name__ == "__main__":
    main()
