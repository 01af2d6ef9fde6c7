"""Benchmark: what the spike detector adds to an analysis, measured in the same run.

10**6 samples of one gyro at 100 Hz: ``find_spikes`` against the analysis of the same gyro
(``analyze_gyro``: octave Allan deviation with confidence, joint fit, segments), in interleaved
rounds, the fastest of each kept (the machine is shared), and the false spikes it found on this
Gaussian noise (about 0.6 per 10**6 expected at most). Target: well under 20 %.

Run: ``.venv/bin/python tests/benchmarks/bench_spikes.py`` (about half a minute).
"""

from __future__ import annotations

import time

import numpy as np

from vgyro_gui.core.analysis import analyze_gyro
from vgyro_gui.core.spikes import find_spikes

SAMPLES = 10**6
RATE_HZ = 100.0


ROUNDS = 5


def timed(function, *args) -> tuple[float, object]:
    start = time.perf_counter()
    result = function(*args)
    return time.perf_counter() - start, result


def main() -> None:
    rng = np.random.default_rng(1)
    rate = 0.02 + rng.normal(0.0, 0.06, SAMPLES) + np.cumsum(rng.normal(0.0, 1e-5, SAMPLES))
    spikes_s = analysis_s = float("inf")
    for _ in range(ROUNDS):
        seconds, spikes = timed(find_spikes, rate)
        spikes_s = min(spikes_s, seconds)
        analysis_s = min(analysis_s, timed(analyze_gyro, rate, RATE_HZ, "g")[0])
    print(f"samples {SAMPLES}: find_spikes {spikes_s:.3f} s, analyze_gyro {analysis_s:.3f} s", end=" ")
    print(f"(fastest of {ROUNDS})")
    print(f"the spike search adds {spikes_s / analysis_s:.0%} to a gyro's analysis")
    print(f"false spikes on this Gaussian noise: {spikes.count}")


if __name__ == "__main__":
    main()
