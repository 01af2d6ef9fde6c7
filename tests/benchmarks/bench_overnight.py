"""Benchmark: ``vgyro analyze`` and ``vgyro fuse`` of an overnight record, 12 h x 3 gyros at 1 kHz.

4.32e7 samples a gyro (issue 32, item 2): the gyros alone are 1.04 GB as float64, their time column
0.35 GB more. Each command runs as a child process (``python -m vgyro_gui``), timed; its peak RSS is
``ru_maxrss`` of that child (``resource.getrusage(RUSAGE_CHILDREN)`` after it ends, each command in a
fresh runner so the figure is its own) and its CPU time user + system. The budget is
:data:`BUDGET_BYTES` (2.5 GB: the record once, its time column, and room for one analysis's work
arrays), printed with each peak's ratio to it. ``fuse --smooth`` needs every filtered state of the
record (the RTS smoother runs backwards over them): with ``--smooth`` it runs too, and its peak is
printed per sample (its memory grows with the record, see :mod:`vgyro_gui.commands.fuse`).

The record is made once into a folder (``--dir``, default a temporary one; ~1.1 GB for the ``.npz``
and ~2.3 GB more for the CSV with ``--csv``): white noise plus a rate random walk, seed 7. On this
2-core machine shared with others the whole run takes 20-60 min: run it rarely, say wall and CPU.

Run: ``.venv/bin/python tests/benchmarks/bench_overnight.py [--dir DIR] [--csv] [--smooth] [--hours H]``.

Measured (12 h, this 2-core machine shared with three other sessions, load 4-7; ``/usr/bin/time -v``
of each command, the same figures as ``ru_maxrss``):

- ``fuse`` .npz: 2.33 GB peak RSS (3.87-3.90 GB a round before), 210 s CPU, 11.0 min wall at load
  7-8 (3.2 min at load 3). The peak is the gap, spike, stuck and motion policy before the fusion
  (``core.gridded.prepare``, 2.31 GB); the fusion's own stages 1.77-2.17 GB.
- ``fuse`` CSV: 2.54 GB, 268 s CPU, 12.0 min wall at load 7-8. The reader keeps the time column in
  the gyros' own block, so it stays (1.38 GB for the record): the reading peaks at 2.50 GB, the noise
  terms' analysis at 2.54 GB, each output's metrics at 2.54 GB.
- ``fuse --smooth``, 1e7 x 3 at 1 kHz (not run at 12 h): 1.33 GB against 1.02 GB without it, 64 bytes
  a sample above the record (VG2's six filtered states in the smoother's temporary file, its smoothed
  output, and VG1's or an Allan phase); 12 h: about 4.2 GB by that count.
- ``analyze``: not run again this round (2.34 GB .npz, 2.44 GB CSV, issue 32's round 10).

Measured (round 13, ``--csv``, commit bd81aed, beside a test suite, load 2-3): peak RSS ``analyze``
.npz 2.38 GB (57.8 s CPU), ``fuse`` .npz 2.33 GB (117.1 s), ``analyze`` CSV 2.41 GB (97.5 s), ``fuse``
CSV 2.37 GB (164.0 s; 2.32 GB a round before); each within the 2.5 GB budget.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

RATE_HZ = 1000.0
GYROS = 3
#: peak memory allowed to either command on the 12 h record, bytes
BUDGET_BYTES = 2.5e9
#: rows written to the CSV at a time
_CSV_BLOCK = 1_000_000

#: run in a child: one command as a grandchild, its peak RSS (bytes) and CPU time (s) printed
_RUNNER = """
import resource, subprocess, sys
done = subprocess.run([sys.executable, "-m", "vgyro_gui", *sys.argv[1:]], stdout=subprocess.DEVNULL)
use = resource.getrusage(resource.RUSAGE_CHILDREN)
print(done.returncode, use.ru_maxrss * 1024, use.ru_utime + use.ru_stime)
"""


def make_record(folder: Path, hours: float, csv: bool) -> list[Path]:
    """The overnight record as ``overnight.npz`` (and ``overnight.csv``), made unless present."""
    rows = int(hours * 3600 * RATE_HZ)
    npz = folder / f"overnight_{hours:g}h.npz"
    paths = [npz]
    if not npz.exists():
        rng = np.random.default_rng(7)
        gyros = np.empty((rows, GYROS))
        for j in range(GYROS):
            gyros[:, j] = rng.standard_normal(rows) * 0.01
            gyros[:, j] += np.cumsum(rng.standard_normal(rows) * 1e-6)
        np.savez(npz, gyros=gyros, rate_hz=np.array(RATE_HZ))
        del gyros
    if csv:
        path = folder / f"overnight_{hours:g}h.csv"
        paths.append(path)
        if not path.exists():
            gyros = np.load(npz)["gyros"]
            with open(path, "w") as out:
                out.write(f"# rate_hz: {RATE_HZ:g}\nt,gyro1,gyro2,gyro3\n")
                for start in range(0, rows, _CSV_BLOCK):
                    block = gyros[start : start + _CSV_BLOCK]
                    t = np.arange(start, start + len(block)) / RATE_HZ
                    np.savetxt(
                        out, np.column_stack([t, block]), fmt=["%.3f"] + ["%.9g"] * GYROS, delimiter=","
                    )
    return paths


def run(command: list[str]) -> tuple[int, float, float, float]:
    """``(exit status, peak RSS bytes, CPU s, wall s)`` of ``vgyro COMMAND``."""
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", _RUNNER, *command], capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - start
    status, peak, cpu = out.stdout.split()
    return int(status), float(peak), float(cpu), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", type=Path, help="folder of the record (made there once)")
    parser.add_argument("--csv", action="store_true", help="also the CSV form (2.3 GB)")
    parser.add_argument(
        "--smooth", action="store_true", help="also fuse --smooth (the whole record's states)"
    )
    parser.add_argument("--hours", type=float, default=12.0, help="record length, h (12)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as temporary:
        folder = args.dir or Path(temporary)
        folder.mkdir(parents=True, exist_ok=True)
        paths = make_record(folder, args.hours, args.csv)
        rows = int(args.hours * 3600 * RATE_HZ)
        budget = BUDGET_BYTES  # for 12 h: the record is held once, so a longer one needs more
        print(f"{args.hours:g} h x {GYROS} gyros at {RATE_HZ:g} Hz: {rows:,} samples a gyro")
        print(f"budget {budget / 1e9:.2f} GB peak RSS per command")
        commands = [[name, str(path)] for path in paths for name in ("analyze", "fuse")]
        if args.smooth:
            commands.append(["fuse", str(paths[0]), "--smooth"])
        for command in commands:
            status, peak, cpu, wall = run([*command, "--json"])
            name, suffix = " ".join([command[0], *command[2:]]), Path(command[1]).suffix
            print(
                f"{name:15s}{suffix:5s} exit {status}  wall {wall:7.1f} s  CPU {cpu:7.1f} s  "
                f"peak {peak / 1e9:5.2f} GB = {peak / budget:4.2f} x budget  "
                f"({peak / (rows * GYROS * 8):4.2f} x the gyros' float64, {peak / rows:5.1f} B a sample)"
            )


if __name__ == "__main__":
    main()
