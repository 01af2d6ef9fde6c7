"""Benchmark: where the CPU time of ``fuse`` goes, stage by stage, on a simulated record with and without
gaps, in the same run (the levers of issue 32).

Each stage function of the pipeline and of the Kalman engines is wrapped to add up its CPU time
(``time.process_time``, the whole process: on a shared machine it varies less than the wall time);
nested stages are counted in their parents too, so the lines do not add up to the total. The record is
the paper's array (Eq. 20 data) of ``--hours`` at 100 Hz, fused as ``vgyro fuse`` does (terms
estimated), once as is and once with bench_fuse.py's gaps (1 % of the rows: 0.5 % single rows, 0.5 % as
1 s bursts); best of ``--repeats`` each, alternating. The comparison job runs in a thread beside the
filters (:mod:`vgyro_gui.core.fusion.beside`), whose CPU time the process counts in every stage it
overlaps; ``--serial`` runs it in the caller's thread instead, so that each stage's line is its own.
The dynamic check runs as a twin record beside each filter's pass (its cost is in theirs).

    .venv/bin/python tests/benchmarks/bench_fusion_stages.py [--hours 1] [--repeats 2] [--serial]

Measured (round 11, the Kalman loops compiled, core.kalman.kernels; load 7-8): ``--hours 8 --repeats 1
--serial``: total 10.96 s CPU without gaps, 13.74 s with 1 % missing; the state recursion 0.50 / 0.88 s,
the filters' gap-free blocks 1.13 s, the blocks with gaps 5.81 s (gains of the runs between gaps 3.23,
item maps 0.58, item-start covariances 0.43). The clean record runs first and carries the process's
one-time costs (its noise terms 6.22 s against 3.39 s for the gapped one), so its ratio (1.25x)
understates what the gaps cost: without the noise terms 4.7 s against 10.4 s. ``--hours 1 --repeats 2
--serial`` (load 6, the state kernels only): 2.31 / 3.24 s CPU (1.40x).
"""

from __future__ import annotations

import argparse
import functools
import time
from collections import defaultdict

from bench_fuse import RATE_HZ, with_gaps

import vgyro_gui.core.fusion.beside as beside
import vgyro_gui.core.fusion.comparison_job as comparison_job
import vgyro_gui.core.fusion.pipeline as pipeline
import vgyro_gui.core.kalman.fast as fast
import vgyro_gui.core.kalman.gaps as gaps
import vgyro_gui.core.kalman.kernels as kernels
from vgyro_gui.core.simulation.paper_array import simulate_paper_array

SPENT: defaultdict[str, float] = defaultdict(float)

STAGES = (
    (pipeline, "terms_analysis", "noise terms (Allan analysis)"),
    (pipeline, "_detrended", "detrend"),
    (pipeline, "correlation_matrix", "correlation"),
    (pipeline, "_omega", "VG1 filter"),
    (pipeline, "_fit_arma", "ARMA fit"),
    (pipeline, "_second_pass", "VG2 filter"),
    (pipeline, "_metrics", "metrics, Allan, comparison"),
    (comparison_job, "run_channel", "  comparison channels"),
    (comparison_job, "output_metrics", "  comparison metrics"),
    (pipeline, "output_metrics", "metrics of the mean, VG1, VG2"),
    (fast.FilterEngine, "block", "Kalman: gap-free blocks"),
    (gaps.GapEngine, "block", "Kalman: blocks with gaps"),
    (kernels, "filter_states", "  time-varying state recursion"),
    (gaps.GapEngine, "_run_gains", "  gains of the runs between gaps"),
    (gaps.GapEngine, "_item_maps", "  item maps"),
    (gaps, "_images", "  item-start covariances"),
)


def _timed(function, label: str):
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        start = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            SPENT[label] += time.process_time() - start

    return wrapper


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0, help="record length (h, at 100 Hz)")
    parser.add_argument("--repeats", type=int, default=2, help="runs of each record (the best is shown)")
    parser.add_argument("--serial", action="store_true", help="the comparison job in the caller's thread")
    args = parser.parse_args()
    if args.serial:
        beside.CONCURRENT_MAX_GYROS = 0
    for owner, name, label in STAGES:
        setattr(owner, name, _timed(getattr(owner, name), label))
    clean = simulate_paper_array(int(args.hours * 3600 * RATE_HZ), seed=2024)
    records = {"without gaps": clean, "1 % missing": with_gaps(clean)}
    best: dict[str, dict[str, float]] = {}
    for _ in range(args.repeats):
        for key, data in records.items():
            SPENT.clear()
            start = time.process_time()
            pipeline.fuse(data, RATE_HZ)
            spent = {"total": time.process_time() - start, **SPENT}
            if key not in best or spent["total"] < best[key]["total"]:
                best[key] = spent
    serial = ", serial" if args.serial else ""
    hours = f"{args.hours:g} h at 100 Hz"
    print(f"fuse on {len(clean):,} x 3 samples ({hours}), CPU s, best of {args.repeats}{serial}")
    print(f"  {'stage':34s}" + "".join(f"{key:>14s}" for key in records))
    for label in ("total", *(label for _, _, label in STAGES)):
        print(f"  {label:34s}" + "".join(f"{best[key].get(label, 0.0):14.2f}" for key in records))
    ratio = best["1 % missing"]["total"] / best["without gaps"]["total"]
    print(f"  ratio with gaps / without: {ratio:.2f}x CPU (issue 32's target: at most 1.5x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
