"""`vgyro analyze` end to end on 2 h x 3 gyros at 100 Hz (720,000 rows of CSV); a script, not a test.

Prints the time to read the file (io.loader), the analysis alone, the whole command in a fresh
process (the budget is 20 s), and, as the reference measured in the same run, allantools.oadev of the
three gyros on the same octave taus (deviation only, no fit, no confidence intervals).

Run: .venv/bin/python tests/benchmarks/bench_analyze.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import allantools
import numpy as np

from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.loader import load_recording

RATE_HZ = 100.0
SAMPLES = 720_000


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "two_hours.csv"
        data = simulate_array(PAPER_PRESET, SAMPLES, RATE_HZ, seed=7)
        t = np.arange(SAMPLES) / RATE_HZ
        np.savetxt(
            path,
            np.column_stack([t, data]),
            delimiter=",",
            header="t,gyro1,gyro2,gyro3",
            comments="",
            fmt="%.9g",
        )
        print(f"{SAMPLES} rows x 3 gyros, {path.stat().st_size / 1e6:.1f} MB CSV")

        t0 = time.perf_counter()
        recording = load_recording(path)
        t_read = time.perf_counter() - t0
        t0 = time.perf_counter()
        analyze_recording(recording)
        t_analysis = time.perf_counter() - t0

        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "analyze", str(path), "--json"],
            capture_output=True,
            text=True,
            check=True,
        )
        t_cli = time.perf_counter() - t0
        assert proc.stdout.startswith("{")

        taus = 2.0 ** np.arange(18) / RATE_HZ
        t0 = time.perf_counter()
        for g in range(3):
            allantools.oadev(recording.gyros[:, g], rate=RATE_HZ, data_type="freq", taus=taus)
        t_ref = time.perf_counter() - t0

    print(f"read the file (load_recording):       {t_read:6.2f} s")
    print(f"analysis (analyze_recording):         {t_analysis:6.2f} s")
    print(f"vgyro analyze --json, fresh process:  {t_cli:6.2f} s (budget 20 s)")
    print(
        f"reference allantools.oadev x 3:       {t_ref:6.2f} s (analysis/reference {t_analysis / t_ref:.2f})"
    )


if __name__ == "__main__":
    main()
