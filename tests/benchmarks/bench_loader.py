"""Benchmark: reading and writing a 2-hour, 3-gyro, 100 Hz recording (720,000 rows x t + 3 gyros).

Reference, measured in the same run: bare ``np.loadtxt`` of the same file (no validation, no
metadata, no gap detection). Prints the write time (CSV and .npz), the load time of
``load_recording``, the bare loadtxt time and their ratio, and the slow-path time when a bad cell
sits on the last line (the precise row-by-row parser finds it).

Memory: each reader runs in a fresh child process; its peak RSS (VmHWM, reset after the imports
through /proc/self/clear_refs; Linux only) less its RSS just before the read, over the float64
size of the file's numbers (rows x columns x 8 bytes), is printed for ``load_recording`` (target:
about 2) and for bare ``np.loadtxt``, and their ratio.

Run: ``.venv/bin/python tests/benchmarks/bench_loader.py`` (about 30 s; ~50 MB in a temporary folder).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

ROWS = 720_000
RATE_HZ = 100.0


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


#: run in a child: peak RSS growth of one read, bytes ("load" = load_recording; bare: "loadtxt" for a
#: CSV, "npload" for an .npz)
_CHILD = """
import sys
import numpy as np
from vgyro_gui.io.loader import load_recording
def status(key):
    return next(int(x.split()[1]) * 1024 for x in open("/proc/self/status") if x.startswith(key + ":"))
path, how, skip = sys.argv[1], sys.argv[2], int(sys.argv[3])
with open("/proc/self/clear_refs", "w") as refs:
    refs.write("5")  # resets VmHWM (the peak RSS) to the RSS now: the imports' peak is forgotten
before = status("VmRSS")
if how == "load":
    load_recording(path)
elif how == "npload":
    archive = np.load(path)
    arrays = [archive[key] for key in archive.files]
else:
    np.loadtxt(path, delimiter=",", skiprows=skip)
print(status("VmHWM") - before)
"""


def peak_growth(path: Path, how: str, skip: int) -> int:
    """Peak RSS growth, bytes, of reading ``path`` the ``how`` way in a fresh process."""
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, str(path), how, str(skip)], capture_output=True, text=True, check=True
    )
    return int(done.stdout)


def main() -> None:
    rng = np.random.default_rng(0)
    t = np.arange(ROWS) / RATE_HZ
    gyros = rng.normal(0.0, 0.01, (ROWS, 3)) + np.array([0.02, -0.01, 0.005])
    with tempfile.TemporaryDirectory() as folder:
        csv = Path(folder) / "two_hours.csv"
        npz = Path(folder) / "two_hours.npz"
        _, write_csv = timed(write_recording, csv, t, gyros, rate_hz=RATE_HZ)
        _, write_npz = timed(write_recording, npz, t, gyros, rate_hz=RATE_HZ)
        print(f"file: {ROWS} rows x (t + 3 gyros), {csv.stat().st_size / 1e6:.1f} MB CSV")
        print(f"write_recording  CSV {write_csv:6.2f} s   npz {write_npz:6.2f} s")

        recording, load_csv = timed(load_recording, csv)
        _, load_npz = timed(load_recording, npz)
        skip = sum(1 for line in csv.read_text().splitlines()[:10] if line.startswith("#")) + 1
        bare, reference = timed(np.loadtxt, csv, delimiter=",", skiprows=skip)
        assert recording.samples == ROWS and np.array_equal(bare[:, 1:], recording.gyros)
        print(f"load_recording   CSV {load_csv:6.2f} s   npz {load_npz:6.2f} s")
        print(
            f"np.loadtxt (bare)    {reference:6.2f} s   "
            f"ratio load_recording / loadtxt = {load_csv / reference:.2f}"
        )

        numbers = ROWS * 4 * 8
        load_peak, bare_peak = peak_growth(csv, "load", skip), peak_growth(csv, "loadtxt", skip)
        print(
            f"peak memory over the numbers' float64 size ({numbers / 1e6:.0f} MB): "
            f"load_recording {load_peak / numbers:.2f}, np.loadtxt {bare_peak / numbers:.2f}, "
            f"ratio {load_peak / bare_peak:.2f}"
        )
        npz_peak, bare_npz_peak = peak_growth(npz, "load", 0), peak_growth(npz, "npload", 0)
        print(
            f"  .npz: load_recording {npz_peak / numbers:.2f}, np.load of every array "
            f"{bare_npz_peak / numbers:.2f}, ratio {npz_peak / bare_npz_peak:.2f}"
        )

        text = csv.read_text()
        (Path(folder) / "bad.csv").write_text(text[: text.rstrip().rfind("\n") + 1] + "7199.99,0.1,x,0.2\n")
        start = time.perf_counter()
        try:
            load_recording(Path(folder) / "bad.csv")
        except DataError as exc:
            print(f"bad last line found in {time.perf_counter() - start:6.2f} s: {str(exc)[-60:]}")


if __name__ == "__main__":
    main()
