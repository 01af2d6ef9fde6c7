"""Benchmark: start-up of ``vgyro --help``, ``vgyro analyze --help`` and ``vgyro gui`` to its first window.

References, measured in the same run (medians of 5 fresh processes):

- ``python -c pass``: the interpreter alone, the floor of any command;
- ``import PySide6.QtWidgets, pyqtgraph``: what any window needs before vgyro's own code runs.

Prints each median and its ratio to the reference, and whether scipy (and statsmodels) were imported
by a window shown and closed with no file open (they should not be: a computation imports them).
The window run needs a display (``make bench`` runs it under xvfb-run). Absolute times follow the
machine's load: read the ratios, and the load printed first.

Run: ``xvfb-run -a .venv/bin/python tests/benchmarks/bench_startup.py`` (about 30 s on an idle machine).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

RUNS = 5
WINDOW_PROBE = (
    "import sys; from vgyro_gui.cli import main; status = main(['gui', '--quit-after', '0']);"
    "print('heavy:', sorted(m for m in ('scipy', 'statsmodels') if m in sys.modules)); sys.exit(status)"
)


def median_seconds(argv: list[str]) -> tuple[float, str]:
    """Median wall time of ``argv`` over :data:`RUNS` fresh processes, and the last run's stdout."""
    times, out = [], ""
    for _ in range(RUNS):
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=True)
        times.append(time.perf_counter() - start)
        out = done.stdout
    return statistics.median(times), out


def main() -> None:
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    py = sys.executable
    floor, _ = median_seconds([py, "-c", "pass"])
    qt_floor, _ = median_seconds([py, "-c", "import PySide6.QtWidgets, pyqtgraph"])
    top, _ = median_seconds([py, "-m", "vgyro_gui", "--help"])
    analyze, _ = median_seconds([py, "-m", "vgyro_gui", "analyze", "--help"])
    print(f"python -c pass            {floor:6.2f} s")
    print(f"vgyro --help              {top:6.2f} s   {top / floor:5.2f} x the bare interpreter")
    print(f"vgyro analyze --help      {analyze:6.2f} s   {analyze / floor:5.2f} x the bare interpreter")
    print(f"import Qt + pyqtgraph     {qt_floor:6.2f} s")
    if not os.environ.get("DISPLAY") and not os.environ.get("QT_QPA_PLATFORM"):
        print("vgyro gui: skipped (no display; run under xvfb-run)")
        return
    window, out = median_seconds([py, "-c", WINDOW_PROBE])
    print(f"vgyro gui, first window   {window:6.2f} s   {window / qt_floor:5.2f} x importing Qt + pyqtgraph")
    print(f"scipy/statsmodels imported by the window: {out.strip().split('heavy:')[-1].strip()}")


if __name__ == "__main__":
    main()
