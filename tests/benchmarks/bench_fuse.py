"""Benchmark: ``vgyro fuse`` end to end on 90,000 x 3 samples (limit 30 s, aim < 5 s).

Writes a simulated Eq. 20 recording (the paper's gyros plus the common ARMA residual) to a temporary
CSV, then times, in the same run:

- ``vgyro fuse FILE --json`` as a subprocess (interpreter start, imports, reading, everything);
- the same in-process, and the pipeline's stages (noise terms, filters, ARMA, Allan, dynamic check);
- the reference: filterpy's step-by-step ``predict()``/``update()`` loop over the same two models
  (VG1 and VG2) on the same data, i.e. only the two filters a textbook implementation would run.

Run: ``.venv/bin/python tests/benchmarks/bench_fuse.py``
"""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from filterpy.kalman import KalmanFilter

from vgyro_gui.cli import main as cli_main
from vgyro_gui.core.fusion.pipeline import estimate_terms, fuse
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


def main() -> int:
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
