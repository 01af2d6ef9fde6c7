"""Benchmark: ``vgyro fuse`` end to end on 90,000 x 3 samples (limit 30 s, aim < 5 s).

Writes a simulated Eq. 20 recording (the paper's gyros plus the common ARMA residual) to a temporary
CSV, then times, in the same run:

- ``vgyro fuse FILE --json`` as a subprocess (interpreter start, imports, reading, everything);
- the same in-process, and the pipeline's stages (noise terms, filters, ARMA, Allan, dynamic check);
- the reference: filterpy's step-by-step ``predict()``/``update()`` loop over the same two models
  (VG1 and VG2) on the same data, i.e. only the two filters a textbook implementation would run.

With ``--gaps``: issue 32's gap check instead. ``fuse`` (terms estimated from the data, as ``vgyro fuse``
does) on 1 h x 3 at 100 Hz with 1 % of the rows missing (0.5 % as single rows, 0.5 % as 1 s bursts)
against the same record without gaps, alternating, best of GAP_REPEATS each; prints both (wall and CPU
time) and their ratio (target at most 1.5x).

With ``--big N`` (e.g. 10000000): the scale check of issue 18 instead. A simulated N x 3 recording
(``.npz``) goes through ``vgyro fuse FILE --json`` under ``/usr/bin/time -v`` (wall and CPU time, peak
memory; limits 60 s and 1.5 GB); the reference is filterpy's loop over VG1 alone, timed on 20,000
samples and scaled to N (it is linear), against the whole pipeline.

Run: ``.venv/bin/python tests/benchmarks/bench_fuse.py [--big N | --gaps]``

Measured with ``--gaps`` (round 11, the Kalman loops compiled, core.kalman.kernels; load 7.5-9 on the 2
cores, so the ratios scatter): the final code (commit "riccati_then: ..."), three runs 1.32x / 1.29x /
1.19x wall, 1.42x / 1.12x / 1.35x CPU (clean 1.37-1.82 s CPU, 1 % missing 1.95-2.05 s); with the state
kernels and riccati_apply only: 1.63x / 1.51x / 1.31x wall, 1.58x / 1.50x / 1.31x CPU; the code before, in
the same quarter hour: 1.35x wall and CPU (2.40 and 3.23 s CPU). What the gaps add is mostly the gains
of the runs between them (interpolated per piece, numpy around the compiled Riccati maps). Round 12 (no
change to the gap engine), three runs at load 3-4: 1.53x / 1.36x / 1.30x wall, 1.50x / 1.31x / 1.29x CPU.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from filterpy.kalman import KalmanFilter

from vgyro_gui.cli import main as cli_main
from vgyro_gui.core.fusion.pipeline import FusionOptions, estimate_terms, fuse
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.io.writer import write_recording

SAMPLES = 90_000
RATE_HZ = 100.0
LIMIT_S = 30.0


def filterpy_omega(model, z: np.ndarray) -> np.ndarray:
    """omega (last state) from filterpy's textbook loop, the reference."""
    kf = KalmanFilter(dim_x=model.F.shape[0], dim_z=z.shape[1])
    kf.x, kf.P, kf.F, kf.H, kf.R = model.x0.copy(), model.P0.copy(), model.F, model.H, model.R
    kf.Q = model.G @ model.Q @ model.G.T
    out = np.empty(len(z))
    for k, zk in enumerate(z):
        kf.predict()
        kf.update(zk)
        out[k] = kf.x[-1]
    return out


BIG_LIMIT_S, BIG_LIMIT_MB = 60.0, 1536.0


def big(samples: int) -> int:
    """``vgyro fuse`` on ``samples`` x 3 under /usr/bin/time -v, against filterpy's VG1 scaled to it."""
    data = simulate_paper_array(samples, seed=7)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.npz"
        write_recording(path, np.arange(samples) / RATE_HZ, data, rate_hz=RATE_HZ)
        del data
        command = ["/usr/bin/time", "-v", sys.executable, "-m", "vgyro_gui", "fuse", str(path), "--json"]
        proc = subprocess.run(command, capture_output=True, text=True)
    if proc.returncode != 0:
        print(proc.stderr)
        return 1

    def field(name: str) -> str:
        return re.search(rf"{re.escape(name)}: (.+)", proc.stderr).group(1).strip()

    wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")
    wall_s = sum(float(v) * 60**i for i, v in enumerate(reversed(wall)))
    cpu_s = float(field("User time (seconds)")) + float(field("System time (seconds)"))
    peak_mb = float(field("Maximum resident set size (kbytes)")) / 1024
    doc = json.loads(proc.stdout)
    probe = simulate_paper_array(20_000, seed=8)
    result = fuse(probe, RATE_HZ, options=FusionOptions(dynamic=False, compare=False))
    start = time.perf_counter()
    filterpy_omega(result.vg1_model, result.fused)
    filterpy_s = (time.perf_counter() - start) * samples / 20_000
    print(
        f"vgyro fuse on {samples:,} x 3 samples (ratio VG1/VG2 {doc['ratio']:.4f}; "
        f"{doc['vg2']['arma']['message']})"
    )
    print(f"  wall {wall_s:7.1f} s (limit {BIG_LIMIT_S:.0f} s)   CPU {cpu_s:7.1f} s   peak {peak_mb:7.0f} MB "
          f"(limit {BIG_LIMIT_MB:.0f} MB)")  # fmt: skip
    print(
        f"  filterpy's loop over VG1 alone, scaled from 20,000 samples: {filterpy_s:7.1f} s "
        f"({filterpy_s / cpu_s:.1f}x the whole pipeline's CPU time)"
    )
    return 0 if wall_s <= BIG_LIMIT_S and peak_mb <= BIG_LIMIT_MB else 1


GAP_SAMPLES, GAP_REPEATS, GAP_TARGET = 360_000, 2, 1.5


def with_gaps(data: np.ndarray, seed: int = 5) -> np.ndarray:
    """``data`` with 0.5 % of its rows missing as single rows and 0.5 % as 1 s bursts (NaN rows)."""
    rng = np.random.default_rng(seed)
    rows = len(data)
    missing = np.zeros(rows, bool)
    burst = int(RATE_HZ)
    starts = rng.choice(rows // burst, rows // 200 // burst, replace=False) * burst
    missing[(starts[:, None] + np.arange(burst)).ravel()] = True
    missing[rng.choice(np.flatnonzero(~missing), rows // 200, replace=False)] = True
    gapped = data.copy()
    gapped[missing] = np.nan
    return gapped


def gaps() -> int:
    """``fuse`` with 1 % of the rows missing against the same record without gaps, same run: wall and
    CPU time of the process (on a shared machine the CPU time varies less)."""
    clean = simulate_paper_array(GAP_SAMPLES, seed=2024)
    gapped = with_gaps(clean)
    timed: dict[str, list[tuple[float, float]]] = {"clean": [], "gapped": []}
    for _ in range(GAP_REPEATS):
        for name, data in (("clean", clean), ("gapped", gapped)):
            start, cpu = time.perf_counter(), time.process_time()
            fuse(data, RATE_HZ)
            timed[name].append((time.perf_counter() - start, time.process_time() - cpu))
    wall = {name: min(t[0] for t in values) for name, values in timed.items()}
    cpu = {name: min(t[1] for t in values) for name, values in timed.items()}
    ratio = wall["gapped"] / wall["clean"]
    share = 100 * np.isnan(gapped[:, 0]).mean()
    print(f"fuse on {GAP_SAMPLES:,} x 3 samples (1 h at 100 Hz), best of {GAP_REPEATS}")
    print(f"  without gaps                 wall {wall['clean']:7.2f} s   CPU {cpu['clean']:7.2f} s")
    print(f"  {share:.2f} % of the rows missing    wall {wall['gapped']:7.2f} s   CPU {cpu['gapped']:7.2f} s")
    print(
        f"  ratio {ratio:.2f}x wall, {cpu['gapped'] / cpu['clean']:.2f}x CPU (target at most {GAP_TARGET}x)"
    )
    return 0 if ratio <= GAP_TARGET else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--big", type=int, metavar="N", help="the scale check on N x 3 samples")
    parser.add_argument("--gaps", action="store_true", help="fuse with 1 % of the rows missing against none")
    args = parser.parse_args()
    if args.gaps:
        return gaps()
    if args.big:
        return big(args.big)
    data = simulate_paper_array(SAMPLES, seed=2024)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "static.csv"
        write_recording(path, np.arange(SAMPLES) / RATE_HZ, data, rate_hz=RATE_HZ)

        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "fuse", str(path), "--json"], capture_output=True, text=True
        )
        subprocess_s = time.perf_counter() - start
        if proc.returncode != 0:
            print(proc.stderr)
            return 1
        doc = json.loads(proc.stdout)

        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            status = cli_main(["fuse", str(path), "--output", str(Path(tmp) / "fused.csv")])
        in_process_s = time.perf_counter() - start
        assert status == 0

    start = time.perf_counter()
    terms = estimate_terms(data, RATE_HZ)
    terms_s = time.perf_counter() - start
    start = time.perf_counter()
    result = fuse(data, RATE_HZ, terms=terms)
    rest_s = time.perf_counter() - start

    start = time.perf_counter()
    ref1 = filterpy_omega(result.vg1_model, result.fused)
    ref2 = filterpy_omega(result.vg2_model, result.fused)
    filterpy_s = time.perf_counter() - start
    diff1 = np.max(np.abs(ref1 - result.vg1)) / np.std(ref1)
    diff2 = np.max(np.abs(ref2 - result.vg2)) / np.std(ref2)

    print(f"vgyro fuse on {SAMPLES:,} x 3 samples (ratio VG1/VG2 {doc['ratio']:.4f})")
    print(f"  subprocess, end to end (--json)      {subprocess_s:7.2f} s   (limit {LIMIT_S:.0f} s, aim 5 s)")
    print(f"  in process (--output FUSED.csv)      {in_process_s:7.2f} s")
    print(f"  pipeline: noise terms (Allan + fit)  {terms_s:7.2f} s")
    print(f"  pipeline: filters, ARMA, Allan, dyn. {rest_s:7.2f} s   (4 filter runs of 90,000 steps)")
    print(f"  filterpy reference, VG1 + VG2 only   {filterpy_s:7.2f} s   (2 filter runs)")
    print(f"  ratio filterpy (2 filters) / whole pipeline: {filterpy_s / (terms_s + rest_s):.1f}x")
    print(f"  max |ours - filterpy| / std: VG1 {diff1:.1e}, VG2 {diff2:.1e}")
    return 0 if subprocess_s < LIMIT_S else 1


if __name__ == "__main__":
    raise SystemExit(main())
