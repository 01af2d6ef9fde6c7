"""Reproduce the paper's Section 5 on simulated Eq. 20 data, and show what drives the ratio.

Prints three Markdown tables to stdout (progress goes to stderr):

1. 1-sigma of VG1 and VG2 and their ratio at 6,000, 60,000 and 90,000 samples, with the defaults of
   ``vgyro fuse``, beside the paper's numbers (mean over the seeds, ratio range in brackets).
2. Sensitivity at 60,000 samples: omega's per-step std, R without quantization, the ARMA fit by
   maximum likelihood, and VG2 given the true (the simulator's) ARMA, each with its static 1-sigma
   and its RMS error on the turntable profile of the dynamic check.
3. The ratio at 60,000 samples when the common ARMA residual of Eq. 20 is made stronger.

Run: ``.venv/bin/python scripts/reproduce_paper.py [--seeds 5]`` (a few minutes on 2 cores; statsmodels'
MLE fits of the 'ARMA by MLE' row take most of it).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace

import numpy as np

from vgyro_gui.core.fusion.dynamic import dynamic_check
from vgyro_gui.core.fusion.models import arma_model
from vgyro_gui.core.fusion.pipeline import FusionOptions, FusionResult, fuse
from vgyro_gui.core.kalman.filter import run_filter
from vgyro_gui.core.simulation.paper_array import (
    PAPER_AR,
    PAPER_MA,
    PAPER_RATE_HZ,
    PAPER_SIGMA2,
    simulate_paper_array,
)

#: the paper's Section 5: samples -> (VG1 1-sigma, VG2 1-sigma, ratio), deg/s
PAPER = {
    6000: (3.3657e-3, 2.3518e-3, 1.4311),
    60000: (3.3124e-3, 2.3277e-3, 1.4230),
    90000: (3.7535e-3, 2.4656e-3, 1.5223),
}
SENSITIVITY_SAMPLES = 60_000
OMEGA_STDS = (1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)
#: the common residual's standard deviation as a multiple of the paper's
RESIDUAL_SCALES = (1.0, 10.0, 30.0, 100.0)


def _log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def section5_table(seeds: list[int]) -> str:
    rows = [
        "| samples | VG1 1-sigma paper | VG1 1-sigma here | VG2 1-sigma paper | VG2 1-sigma here "
        "| ratio paper | ratio here [range] | mean of 3 gyros here | omega step here "
        "| paper's ratio reproduced? |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for samples, (p1, p2, pr) in PAPER.items():
        results = []
        for seed in seeds:
            start = time.perf_counter()
            results.append(fuse(simulate_paper_array(samples, seed=seed), PAPER_RATE_HZ))
            _log(f"{samples} samples, seed {seed}: {time.perf_counter() - start:.2f} s")
        vg1 = np.mean([r.vg1_std for r in results])
        vg2 = np.mean([r.vg2_std for r in results])
        ratios = [r.ratio for r in results]
        mean = np.mean([r.mean_std for r in results])
        omega = np.mean([r.omega_std for r in results])
        rows.append(
            f"| {samples:,} | {p1:.4e} | {vg1:.4e} | {p2:.4e} | {vg2:.4e} | {pr:.2f} "
            f"| {np.mean(ratios):.3f} [{min(ratios):.3f}, {max(ratios):.3f}] | {mean:.4e} | {omega:.2e} "
            f"| {_verdict(np.mean(ratios), pr)} |"
        )
    return "\n".join(rows)


def _verdict(ratio: float, paper_ratio: float) -> str:
    if abs(ratio - paper_ratio) <= 0.05 * paper_ratio:
        return "yes (within 5 %)"
    ours, theirs = 100 * (1 - 1 / ratio), 100 * (1 - 1 / paper_ratio)
    return f"no: {ratio:.3f} against {paper_ratio:.2f} (VG2 {ours:.1f} % below VG1, not {theirs:.0f} %)"


def _true_arma_vg2(r: FusionResult) -> tuple[float, float]:
    """VG2's static 1-sigma and dynamic RMS when its ARMA is the simulator's (the paper's) one."""
    m1 = r.vg1_model
    n = len(r.names)
    model = arma_model(
        m1.Q[:n, :n], m1.R, float(m1.Q[n, n]), 1.0 / r.rate_hz, PAPER_AR, PAPER_MA, PAPER_SIGMA2
    )
    vg2 = run_filter(model, r.fused).x[:, -1]
    dyn = dynamic_check(r.fused, r.rate_hz, r.names, m1, model, r.warmup_samples)
    return float(np.std(vg2[r.warmup_samples :])), dyn.vg2_rms


def sensitivity_table(seeds: list[int]) -> str:
    data = {seed: simulate_paper_array(SENSITIVITY_SAMPLES, seed=seed) for seed in seeds}
    base = FusionOptions()
    # (label, options, also run VG2 with the true ARMA)
    cases: list[tuple[str, FusionOptions, bool]] = [("defaults (omega step K_min sqrt(T))", base, True)]
    cases += [(f"omega step {s:g} deg/s", replace(base, omega_std=s), s == 1e-3) for s in OMEGA_STDS]
    cases += [
        ("defaults, R without quantization", replace(base, quantization_in_r=False), False),
        ("defaults, ARMA by MLE", replace(base, arma_method="mle"), False),
        (
            "omega step 1e-3, R without quantization",
            replace(base, omega_std=1e-3, quantization_in_r=False),
            False,
        ),
    ]
    rows = [
        "| case | VG1 1-sigma | VG2 1-sigma | ratio VG1/VG2 | dynamic RMS mean | dynamic RMS VG1 "
        "| dynamic RMS VG2 |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for label, options, with_true_arma in cases:
        results = []
        for seed, d in data.items():
            start = time.perf_counter()
            results.append(fuse(d, PAPER_RATE_HZ, options=options))
            _log(f"{label}, seed {seed}: {time.perf_counter() - start:.2f} s")
        rows.append(_row(label, results))
        if with_true_arma:
            true = [_true_arma_vg2(r) for r in results]
            vg1 = np.mean([r.vg1_std for r in results])
            vg2 = np.mean([v[0] for v in true])
            rows.append(
                f"| {label}, VG2 with the true ARMA | {vg1:.3e} | {vg2:.3e} | {vg1 / vg2:.3f} | | "
                f"| {np.mean([v[1] for v in true]):.3g} |"
            )
    return "\n".join(rows)


def residual_table(seeds: list[int]) -> str:
    rows = [
        "| common residual std | VG1 1-sigma | VG2 1-sigma | ratio VG1/VG2 [range] |",
        "|---|---:|---:|---:|",
    ]
    for scale in RESIDUAL_SCALES:
        results = []
        for seed in seeds:
            d = simulate_paper_array(SENSITIVITY_SAMPLES, seed=seed, residual_sigma2=PAPER_SIGMA2 * scale**2)
            results.append(fuse(d, PAPER_RATE_HZ, options=FusionOptions(dynamic=False)))
            _log(f"residual x{scale:g}, seed {seed}")
        ratios = [r.ratio for r in results]
        label = "the paper's (1.2e-3 deg/s)" if scale == 1 else f"{scale:g} x the paper's"
        rows.append(
            f"| {label} | {np.mean([r.vg1_std for r in results]):.3e} "
            f"| {np.mean([r.vg2_std for r in results]):.3e} "
            f"| {np.mean(ratios):.3f} [{min(ratios):.3f}, {max(ratios):.3f}] |"
        )
    return "\n".join(rows)


def _row(label: str, results: list[FusionResult]) -> str:
    def avg(values) -> float:
        return float(np.mean(list(values)))

    vg1, vg2 = avg(r.vg1_std for r in results), avg(r.vg2_std for r in results)
    dyn = [r.dynamic for r in results]
    return (
        f"| {label} | {vg1:.3e} | {vg2:.3e} | {avg(r.ratio for r in results):.3f} "
        f"| {avg(d.mean_rms for d in dyn):.3g} | {avg(d.vg1_rms for d in dyn):.3g} "
        f"| {avg(d.vg2_rms for d in dyn):.3g} |"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds per table row (default 5)")
    args = parser.parse_args()
    seeds = list(range(1, args.seeds + 1))
    print(f"### Section 5 on simulated Eq. 20 data (defaults of `vgyro fuse`, mean of {len(seeds)} seeds)\n")
    print(section5_table(seeds))
    print(
        f"\n### What drives the ratio ({SENSITIVITY_SAMPLES:,} samples, mean of {len(seeds)} seeds; deg/s)\n"
    )
    print(sensitivity_table(seeds))
    print(f"\n### The ratio against the common residual's strength ({SENSITIVITY_SAMPLES:,} samples)\n")
    print(residual_table(seeds))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
