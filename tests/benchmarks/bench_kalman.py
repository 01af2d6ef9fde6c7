"""Benchmark: the batch Kalman engine against filterpy's per-step loop, same run, same data.

1. run_filter on 90,000 x 3 samples of the paper's 6-state ARMA model and the 4-state conventional one:
   times (first call and best of a few), ratio to filterpy, the largest difference over each state's
   standard deviation (the issue's 1e-9 criterion), and how many samples had their own gain before the
   converged one took over.
2. A slowly converging 6-state model like the 8 h VG2 (AR root 1.8e-6 inside the unit circle: the gain
   never converges within the record) over SLOW_SAMPLES samples in SEGMENT blocks: the engine with
   interpolated gains (core.kalman.gain_interpolation) against the exact per-step Riccati path
   (``interpolate=False``) in the same run, their largest difference over each state's standard
   deviation, the share of samples that still ran the per-step recursion, and filterpy's time on the
   first FILTERPY_SAMPLES samples scaled to the whole record (its cost per sample is constant).

    .venv/bin/python tests/benchmarks/bench_kalman.py

Measured (round 11, the Kalman loops compiled with numba, core.kalman.kernels; load 8-9 on the 2
cores, so read the ratios): numba imported and the kernels loaded from numba's cache by the first filter
0.48 s CPU, once per process; ARMA 6-state 67x filterpy on the first call (best 135x), conventional 152x;
slow VG2-like model over 2.9e6 samples 2.02 s, 104x filterpy, 3.7x the exact per-step path; largest
differences 4.1e-11 (filterpy) and 1.1e-10 (per-step path) of each state's std. The code before (round
10, load 1-3): ARMA 38x (best 84x), conventional 85x (best 90x), slow model 2.49 s, 73x filterpy.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "core"))

from test_kalman import (  # noqa: E402
    arma_matrices,
    conventional_matrices,
    filterpy_filter,
    gyro_data,
    relative_difference,
)
from test_kalman_interpolation import engine_blocks, slow_arma_matrices  # noqa: E402

from vgyro_gui.core.kalman.fast import FilterEngine  # noqa: E402
from vgyro_gui.core.kalman.filter import SEGMENT, run_filter  # noqa: E402

SAMPLES = 90_000
REPEATS = 5  # run_filter only (filterpy runs once): this machine is shared, single timings vary 2x
SLOW_SAMPLES = 2_880_000  # 8 h at 100 Hz
FILTERPY_SAMPLES = 30_000


def kernels_loaded() -> None:
    """Import numba and load the compiled kernels (core.kalman.kernels) once, as the first filter of a
    process does, so that the first-call times below are the filter's own."""
    start, cpu = time.perf_counter(), time.process_time()
    run_filter(arma_matrices(), gyro_data(100, seed=1))
    print(
        f"numba imported and the kernels loaded by a first filter of 100 samples: "
        f"{time.perf_counter() - start:.2f} s wall, {time.process_time() - cpu:.2f} s CPU (once per process)"
    )


def paper_models() -> None:
    Z = gyro_data(SAMPLES, seed=11)
    for name, make in (("ARMA 6-state", arma_matrices), ("conventional 4-state", conventional_matrices)):
        model = make()
        times = []
        for _ in range(REPEATS):
            start = time.perf_counter()
            result = run_filter(model, Z)
            times.append(time.perf_counter() - start)
        start = time.perf_counter()
        reference, _, _ = filterpy_filter(model, Z)
        theirs = time.perf_counter() - start
        first, best = times[0], min(times)
        print(
            f"{name}: run_filter first call {first:.3f} s (best of {REPEATS} {best:.3f} s), "
            f"filterpy {theirs:.3f} s, ratio {theirs / first:.1f}x (best {theirs / best:.1f}x), "
            f"max |diff| / std {relative_difference(result.x, reference):.2e}"
        )
        exact = FilterEngine(model).block(model.x0, model.P0, Z[:SEGMENT]).exact_steps
        print(f"  own gain for the first {exact} samples, then the converged gain")


def slow_model() -> None:
    model, Z = slow_arma_matrices(), gyro_data(SLOW_SAMPLES, seed=12)
    timed = {}
    for interpolate in (True, False):
        start = time.perf_counter()
        states, own, riccati = engine_blocks(model, Z, interpolate)
        timed[interpolate] = (time.perf_counter() - start, states, riccati)
    start = time.perf_counter()
    filterpy_filter(model, Z[:FILTERPY_SAMPLES])
    theirs = (time.perf_counter() - start) * SLOW_SAMPLES / FILTERPY_SAMPLES
    new, exact = timed[True], timed[False]
    print(
        f"slow VG2-like 6-state, {SLOW_SAMPLES} samples: interpolated gains {new[0]:.2f} s, exact per-step "
        f"path {exact[0]:.2f} s (ratio {exact[0] / new[0]:.1f}x), filterpy ~{theirs:.0f} s scaled from "
        f"{FILTERPY_SAMPLES} samples (ratio {theirs / new[0]:.0f}x)"
    )
    print(
        f"  max |diff| / std against the exact path {relative_difference(new[1], exact[1]):.2e}; "
        f"per-step Riccati gains for {new[2]} samples ({100 * new[2] / SLOW_SAMPLES:.2f} %), "
        f"the rest interpolated"
    )


if __name__ == "__main__":
    kernels_loaded()
    paper_models()
    slow_model()
