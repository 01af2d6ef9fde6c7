"""Benchmark: vgyro's overlapping Allan deviation against allantools.oadev, measured in the same run.

10**7 rate samples of a simulated gyro (white rate noise plus a slow random walk of the bias) at 100 Hz,
22 octave taus (m = 1 ... 2**21) given to both as the same array of seconds. Prints both times, their
ratio, the largest relative difference of the deviations, and the time with confidence intervals on.

Run: ``.venv/bin/python tests/benchmarks/bench_allan.py`` (about half a minute; needs ~1 GB of memory).
"""

from __future__ import annotations

import time

import allantools
import numpy as np

from vgyro_gui.core.allan.deviation import allan_deviation

SAMPLES = 10**7
RATE_HZ = 100.0
TAUS_S = 2.0 ** np.arange(22) / RATE_HZ


def simulated_rate(seed: int = 1) -> np.ndarray:
    """Gyro rate in deg/s: 0.01 deg/s white noise plus a random-walk bias, 0.02 deg/s mean."""
    rng = np.random.default_rng(seed)
    white = rng.normal(0.0, 0.01, SAMPLES)
    walk = np.cumsum(rng.normal(0.0, 1e-6, SAMPLES))
    return 0.02 + white + walk


def timed(function, *args, **kwargs):
    """``(seconds, result)`` of one call."""
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def main() -> None:
    rate = simulated_rate()
    ours_s, ours = timed(allan_deviation, rate, RATE_HZ, taus=TAUS_S, confidence=False)
    theirs_s, (taus, devs, _errors, counts) = timed(
        allantools.oadev, rate, rate=RATE_HZ, data_type="freq", taus=TAUS_S
    )
    with_ci_s, with_ci = timed(allan_deviation, rate, RATE_HZ, taus=TAUS_S, confidence=True)

    assert ours.m.size == 22 and np.allclose(taus, ours.tau), "both must use the same 22 taus"
    assert np.array_equal(counts, ours.n), "term counts differ"
    max_rel = float(np.max(np.abs(ours.adev / devs - 1.0)))
    ratio = theirs_s / ours_s
    print(f"samples {SAMPLES}, taus {ours.m.size} (m = 1 ... {ours.m[-1]})")
    print(f"vgyro allan_deviation(confidence=False): {ours_s:8.3f} s")
    print(f"allantools.oadev:                        {theirs_s:8.3f} s")
    print(f"speed-up: {ratio:.2f}x (must be >= 3)")
    print(f"max relative difference of adev: {max_rel:.2e} (must be <= 1e-9)")
    print(f"vgyro allan_deviation(confidence=True):  {with_ci_s:8.3f} s")
    print(f"  alpha per tau: {with_ci.alpha.tolist()}")
    print(f"  edf range: {with_ci.edf.min():.3g} ... {with_ci.edf.max():.3g}")
    print("PASS" if ratio >= 3.0 and max_rel <= 1e-9 else "FAIL")


if __name__ == "__main__":
    main()
