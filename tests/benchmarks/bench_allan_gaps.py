"""Benchmark: the gap-tolerant overlapping Allan deviation against the gap-free one, same run.

10**7 rate samples at 100 Hz (white noise plus a random-walk bias), 22 octave taus. Three cases,
each timed with and without the confidence intervals (noise ID, EDF): no gaps (the ordinary path);
3 % of the samples missing (2.8 % as 1 s bursts, 0.2 % single); 1 % missing as single samples
(the worst case: at m >= 100 every window touches a gap). Prints each time and its ratio to the
gap-free one; the target is <= 1.5x. The reference for allantools is ``bench_allan.py``
(allantools cannot treat gaps in rate data: its cumulative sum turns everything after the first
into NaN).

Measured (round 5, load ~1, three runs, after numpy's hugepage advice was turned off where the kernel
compacts for it, :mod:`vgyro_gui.hugepages`): with confidence 1.21-1.28x in every run (bursts / single:
1.23 / 1.24, 1.24 / 1.27, 1.28 / 1.21), without 1.42-1.59x (1.49 / 1.50, 1.48 / 1.53, 1.59 / 1.42).
Before that fix, with confidence 1.06-2.2x: the fastest of five swung by +-30 % with the kernel time of
the page faults of fresh 80 MB arrays (the noise ID's, in both paths).

Run: ``.venv/bin/python tests/benchmarks/bench_allan_gaps.py`` (a few minutes; ~1.5 GB of memory).
"""

from __future__ import annotations

import time

import numpy as np

from vgyro_gui.core.allan.deviation import allan_deviation

SAMPLES = 10**7
RATE_HZ = 100.0
ROUNDS = 5


def cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(1)
    clean = 0.02 + rng.normal(0.0, 0.01, SAMPLES) + np.cumsum(rng.normal(0.0, 1e-6, SAMPLES))
    bursts = clean.copy()
    for start in rng.integers(0, SAMPLES - 100, int(0.028 * SAMPLES / 100)):
        bursts[start : start + 100] = np.nan
    bursts[rng.random(SAMPLES) < 0.002] = np.nan
    single = clean.copy()
    single[rng.random(SAMPLES) < 0.01] = np.nan
    return {"no gaps": clean, "3 % (bursts)": bursts, "1 % (single)": single}


def timed(data: np.ndarray, confidence: bool) -> float:
    start = time.perf_counter()
    allan_deviation(data, RATE_HZ, taus="octave", confidence=confidence)
    return time.perf_counter() - start


def main() -> None:
    data = cases()
    ok = True
    for confidence in (True, False):
        # rounds interleave the cases, and each case keeps its fastest round: the machine is shared
        best = {name: timed(x, confidence) for name, x in data.items()}
        for _ in range(ROUNDS - 1):
            for name, x in data.items():
                best[name] = min(best[name], timed(x, confidence))
        base = best["no gaps"]
        print(f"confidence={confidence}: no gaps {base:.3f} s (fastest of {ROUNDS})")
        for name in ("3 % (bursts)", "1 % (single)"):
            ratio = best[name] / base
            ok &= ratio <= 1.5 or not confidence
            print(f"  {name:14s} {best[name]:.3f} s, {ratio:.2f}x the gap-free time")
    print("PASS (with confidence, as the analysis runs it)" if ok else "FAIL")


if __name__ == "__main__":
    main()
