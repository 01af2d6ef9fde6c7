"""Benchmark: run_filter against filterpy's per-step loop on 90,000 x 3 samples of the paper's 6-state
ARMA model (and the 4-state conventional one), same run, same data. Prints times (run_filter's first
call and its best of a few), ratios, the largest difference over each state's standard deviation (the
issue's 1e-9 criterion), and how many samples the engine filtered with their own gain before switching
to the converged one.

    .venv/bin/python tests/benchmarks/bench_kalman.py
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

from vgyro_gui.core.kalman.fast import FilterEngine  # noqa: E402
from vgyro_gui.core.kalman.filter import SEGMENT, run_filter  # noqa: E402

SAMPLES = 90_000
REPEATS = 5  # run_filter only (filterpy runs once): this machine is shared, single timings vary 2x


def main() -> None:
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


if __name__ == "__main__":
    main()
