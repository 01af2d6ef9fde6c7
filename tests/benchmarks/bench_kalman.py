"""Benchmark: run_filter against filterpy's per-step loop on 90,000 x 3 samples of the paper's 6-state
ARMA model (and the 4-state conventional one), same run, same data. Prints times, ratio, and the
largest difference over each state's standard deviation (the issue's 1e-9 criterion).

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
    filterpy_states,
    gyro_data,
    relative_difference,
)

from vgyro_gui.core.kalman import run_filter  # noqa: E402

SAMPLES = 90_000


def main() -> None:
    Z = gyro_data(SAMPLES, seed=11)
    for name, make in (("ARMA 6-state", arma_matrices), ("conventional 4-state", conventional_matrices)):
        model = make()
        start = time.perf_counter()
        result = run_filter(model, Z)
        ours = time.perf_counter() - start
        start = time.perf_counter()
        reference, _ = filterpy_states(model, Z)
        theirs = time.perf_counter() - start
        print(
            f"{name}: run_filter {ours:.3f} s, filterpy {theirs:.3f} s, ratio {theirs / ours:.1f}x, "
            f"max |diff| / std {relative_difference(result.x, reference):.2e}"
        )


if __name__ == "__main__":
    main()
