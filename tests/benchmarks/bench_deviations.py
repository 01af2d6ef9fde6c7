"""Benchmark: vgyro's MDEV, overlapping HDEV and TOTDEV against allantools, measured in the same run.

10**6 rate samples of a simulated gyro (white rate noise plus a random-walk bias) at 100 Hz, octave
taus (m = 1 ... 2**17 for MDEV and HDEV, ... 2**18 for TOTDEV) given to both as the same array of
seconds. Prints for each deviation both times, their ratio (allantools / vgyro, like for like: the
deviation alone; must be >= 1), the largest relative difference, and vgyro's time and ratio with
Stable32's noise identification and confidence bounds on, which allantools does not compute (its
``errors`` are dev/sqrt(n)); measured with bounds: 1.1-1.6x.

Run: ``.venv/bin/python tests/benchmarks/bench_deviations.py`` (about a minute).
"""

from __future__ import annotations

import time

import allantools
import numpy as np

from vgyro_gui.core.allan.deviations import deviation

SAMPLES = 10**6
RATE_HZ = 100.0
REFERENCE = {"mdev": allantools.mdev, "hdev": allantools.ohdev, "totdev": allantools.totdev}
OCTAVES = {"mdev": 18, "hdev": 18, "totdev": 19}  # m up to n // 4 (n // 2 for TOTDEV), as Stable32


def simulated_rate(seed: int = 1) -> np.ndarray:
    """Gyro rate in deg/s: 0.01 deg/s white noise plus a random-walk bias, 0.02 deg/s mean."""
    rng = np.random.default_rng(seed)
    return 0.02 + rng.normal(0.0, 0.01, SAMPLES) + np.cumsum(rng.normal(0.0, 1e-6, SAMPLES))


def timed(function, *args, **kwargs):
    """``(seconds, result)`` of the best of two calls."""
    best, result = float("inf"), None
    for _ in range(2):
        start = time.perf_counter()
        result = function(*args, **kwargs)
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    rate = simulated_rate()
    passed = True
    print(f"samples {SAMPLES}, octave taus")
    for kind, reference in REFERENCE.items():
        taus_s = 2.0 ** np.arange(OCTAVES[kind]) / RATE_HZ
        ours_s, ours = timed(deviation, rate, RATE_HZ, kind, taus=taus_s, confidence=False)
        theirs_s, (taus, devs, _errors, counts) = timed(
            reference, rate, rate=RATE_HZ, data_type="freq", taus=taus_s
        )
        with_ci_s, _ = timed(deviation, rate, RATE_HZ, kind, taus=taus_s, confidence=True)
        same_grid = np.allclose(taus, ours.tau) and np.array_equal(counts, ours.n)
        assert same_grid, f"{kind}: taus or counts differ"
        max_rel = float(np.max(np.abs(ours.adev / devs - 1.0)))
        ratio = theirs_s / ours_s
        ratio_ci = theirs_s / with_ci_s
        print(
            f"{kind:7s} taus {ours.m.size} (m <= {ours.m[-1]}): vgyro {ours_s:6.3f} s, with bounds "
            f"{with_ci_s:6.3f} s; allantools {theirs_s:6.3f} s; ratio {ratio:.2f}x ({ratio_ci:.2f}x with "
            f"bounds); max relative difference {max_rel:.1e} (must be <= 1e-9)"
        )
        passed &= ratio >= 1.0 and max_rel <= 1e-9
    print("PASS" if passed else "FAIL")


if __name__ == "__main__":
    main()
