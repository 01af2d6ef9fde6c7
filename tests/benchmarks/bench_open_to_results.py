"""Open -> all results in the GUI for a long recording, against the same steps run serially in core.

The window reads the file in a worker, analyses it once (the Allan tab and the Fusion tab share the
workspace's analysis) and fuses it with the Allan tab's terms. The reference is the same three
steps called one after the other without the GUI, measured in the same run (the ratio is the GUI's
overhead; the old window analysed twice). The CPU time of the process (all threads) for the fusion and
the whole is printed too: on a shared machine it varies less than the wall time, and the GUI's own
work while the filters run shows in it; so does the GUI thread's own CPU time during the fusion (it holds
the GIL the filters need).

    xvfb-run -a .venv/bin/python tests/benchmarks/bench_open_to_results.py [--hours 8] [--runs 3]

Each measurement runs in a Python process of its own, as a user meets it: nothing imported or cached
before (until round 11 the window ran after the serial core in one process and found the AVAR
correlation and scipy's and statsmodels' modules ready: 2-4 s it did not pay). The window is measured
twice: opened 5 s after it appears (a user picking the file while it loads the heavy libraries,
core.preload), and at once (``vgyro gui FILE``).

Measured (round 9, 8 h x 3, on a machine shared by eight sessions, load average 6-20 on its 2 cores: the
wall times are the load's, the CPU times the code's): before, CPU 39.3 s in the GUI (fusion 28.6 s;
serially in core: read 3.7, analysis 6.0, fusion 24.8 with the profiler on), wall 80.6 s; the fusion's
largest cost was the ARMA fit's maximum-likelihood fallback (the LS fit's AR root inside the unit circle,
its reflection rejected: ~345 statsmodels likelihood passes over 16,384 samples), whose 3 x 3 BLAS calls
kept OpenBLAS's second thread spinning. After (one BLAS thread for that fit, the comparison job beside the
filters, the gyros analysed side by side): CPU 26.0 s in the GUI (fusion 16.2 s), wall 226 s at load 20;
with the dynamic check beside VG2 too, run while bench_live_hour.py ran: CPU 32.4 s (fusion 20.8 s; core
serially 29.5 and 16.8), wall 139 s at load 12-15 (the CPU of a process grows with the machine's load).
The 8 s of issue 32 needs the CPU itself below ~14 s on two free cores: the ARMA fallback (~9 s of CPU
alone) would have to go first.

Round 10, on a quiet machine (load 0.6-1.0): 27.3 s wall (read 6.1, analysis 3.1, fusion 18.1; CPU 36.4 s)
before, 16.0 s after (read 2.3, analysis 3.3, fusion 10.5; CPU 20.1 s): the ARMA fallback's likelihood
scaled (statsmodels' absolute 1e-19 tolerance had it maximise another likelihood, 345 evaluations; 33
now, with sigma2 concentrated out), the CSV blocks through pandas's C reader, the partial previews paced
to a fifth of the GUI thread, the dynamic check as twins in the filters' passes. What is left: VG2's
time-varying state recursion (3.8 s), VG1 (1.2 s), the analysis (3.3 s wall).

Round 11 (the Fusion tab's drawing made in the fusion's worker, long curves drawn from min/max levels at
the plot's pixel width), at load 5-8 from other sessions, so only the CPU figures compare: before
(7c8242f) the GUI thread's own CPU during the fusion 1.52 s (fusion CPU 12.6 s, total 19.9 s; wall 32.5
s), after 0.57 s (fusion CPU 12.3 s, total 19.7 s; wall 38.8 s at load 6-8). The run keeps no output
series: the 12 h x 3 at 1 kHz record (``gui(path, timeout_s)`` on overnight_12h.npz) opened to all results
at 4.31 GB peak RSS, 6.2 GB before (its peak is the pipeline's own, in the fusion's last stages, with the
record and the detrended copy held beside it). With all of round 11 merged (the Kalman state recursions
compiled with numba, the AVAR correlation computed once beside the first gyro, the recording's checks
side by side, the heavy libraries preloaded) and each measurement in a fresh process, at load 1.3-1.4:
the window opened 5 s after it appears 10.86 s (read 2.19, analysis 3.46, fusion 5.21; CPU 16.8 s; the GUI
thread 0.43 s during the fusion), opened at once 16.83 s (read 5.90 while the libraries load beside it),
the core serially 14.61 s. The round started at 13.03 s measured the old way (the window after the core
in one process, warm). Left for the 8 s: the read (2.2 s for 147 MB of CSV), the analysis (3.5 s: tone
spectra ~1 s a gyro, the AVAR correlation 1.2 s once), the fusion (5.2 s: VG1 and VG2 2.0, the ARMA fit
0.8, the outputs' metrics and Allan deviations 0.6, omega's step 0.5, the duplicates check 0.3, the
detrend 0.3). The 12 h x 3 at 1 kHz .npz opened to all results in 172.6 s at 4.23 GB peak RSS.

Round 12 (the tone search's Welch spectra windowed into one cache-sized buffer: find_tones 0.72-0.74
-> 0.21-0.26 s of CPU a gyro; the CSV blocks screened once and handed to pandas as bytes, the rate
check column by column, the gap threshold once: load_recording 1.12-1.29 -> 0.94-1.01 s of CPU, least
of 5 in each of 2-3 alternating runs; the gyros alone in the parsed table's memory), on a machine at
load 6-7 from other sessions, so the wall times are the load's: before (3dfbf86) the window
opened 5 s after it appears 24.03 s (read 5.33, analysis 7.53, fusion 11.17; CPU 19.97 s), after 17.61
and 12.63 s in two runs (read 3.08 / 2.42, analysis 4.58 / 3.69, fusion 9.96 / 6.51; CPU 12.87 / 12.94
s); the core serially 24.71 s (CPU 16.75) before, 24.71 / 14.35 s (CPU 16.25 / 14.08) after. At that
load the CPU of a process varies by ~2 s from run to run (before: the window's fusion 9.53 s of CPU,
opened at once 7.92 s), so only the parts measured alone compare closely (the commit messages).
With all of round 12 merged (also the duplicates check in one pass, 0.43 against 1.52 s), at load 1.2-1.4,
two runs: the window opened 5 s after it appears 9.83 / 10.71 s (read 2.30 / 2.24, analysis 2.88 / 3.20,
fusion 4.65 / 5.27; CPU 13.99 / 15.67 s; the GUI thread 0.40 s during the fusion), opened at once 10.94 /
14.65 s, the core serially 8.91 / 10.97 s (round 11 at load 1.4: 10.86, 16.83 and 14.61 s). Not the 8 s:
VG2's and the full model's gains settle with a time constant of ~330,000 steps, so their 2.9e6 steps all
run the exact path (1.1 and 1.2 s of CPU), the ARMA fit falls back to maximum likelihood here (0.8 s),
and pandas's parse is ~0.7 s; every phase keeps both cores busy.

Round 13 (the ARMA fit's likelihood a numba filter without the GIL, 1.06 -> 0.22-0.27 s, and the
comparison job no longer stands still beside it; the Fusion tab's drawing 0.45-0.54 -> 0.23 s of the
fusion worker's CPU; the CSV's plain blocks parsed in two threads; the duplicates check on contiguous
columns, 0.40 -> 0.14 s), on another machine of 2 cores, quiet (load 0.5-1.4), against round 12's end
(86ef23a) in the same session, alternating, two runs each:

    ============================  =============  =============
    opened 5 s after it appears   86ef23a        round 13
    ============================  =============  =============
    read                          2.47 / 1.98 s  1.58 / 1.46 s
    analysis                      2.01 / 2.37 s  2.04 / 2.12 s
    fusion                        5.09 / 4.60 s  2.98 / 3.20 s
    total                         9.57 / 8.95 s  6.60 / 6.78 s
    CPU (total)                   14.8 / 12.8 s  10.3 / 10.5 s
    opened at once (total)        11.0 / 11.7 s  9.8 / 10.0 s
    core serially (total)         8.8 / 9.8 s    7.6 / 8.0 s
    ============================  =============  =============

The GUI thread's own CPU during the fusion 0.40 -> 0.33 s. Opened at once the read takes 3.5-3.8 s: the
heavy libraries and the kernels load beside it (about 2.5 s of CPU on the same two cores).

Round 16 (the analysis' pool measures every gyro beside the AVAR correlation and fits them after it, the
correlation's flicker sums without a sine of their grid: 0.32 -> 0.06 s, the correlation 0.68-0.86 ->
0.50 s), on this project's 2-core VM, whose speed drifted through the session (the same code's CPU for
Open -> results 7.8 s in one run and 12.6 s in another 35 minutes later, the faster one with a stray
simulated board taking a fifth of a core beside it), so only runs alternated in ABBA order compare (A
then B each time favoured A while the machine slowed). Against round 15's code (88f36f8), 8 windows each
way, opened 5 s after they appear: medians 6.81 -> 6.42 s (read 1.49 -> 1.41, analysis 1.90 -> 1.69,
fusion 3.34 -> 3.25; CPU of the process 10.55 -> 10.15 s); within the 8 s budget in 7 of 8 either way
(8.19 and 8.20 s the slowest). This benchmark's own run (``--runs 3``): medians 7.27 s (totals 8.96,
7.27, 6.57; at once 7.91-10.39) in one run, 5.18 s (5.71, 5.01, 5.18; at once 6.47-7.18) in another, the
machine's speed apart.

Round 17 (the same code, 2267675, with the machine's yardstick before each window: ``machine_yardstick``,
the median CPU time of one fixed piece of work over 3 s): totals 6.45, 7.92, 7.16 s (median 7.16; at once
8.17-8.63), within the 8 s budget in 3 of 3, the yardstick 1.59, 2.26, 2.53 ms before them: the fastest
total came on the fastest machine; load 1.5-1.6.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from machine_yardstick import run as yardstick_run

#: seconds between the window's appearance and the Open (the user picking a file)
IDLE_S = 5.0
#: issue 32's budget from Open to all three tabs' results, s
BUDGET_S = 8.0
#: seconds of the machine's yardstick before each window
YARDSTICK_S = 3.0


def make_recording(hours: float, folder: Path) -> Path:
    from vgyro_gui.commands.simulate import write_simulation

    path = folder / f"bench_{hours:g}h.csv"
    write_simulation(path, "paper", int(hours * 3600 * 100), 100.0, 8, "deg/s", 8)
    return path


def serial_core(path: Path) -> dict[str, float]:
    from vgyro_gui.core.analysis import analyze_recording
    from vgyro_gui.core.fusion.recording_input import fuse_input, fusion_input
    from vgyro_gui.io.loader import load_recording
    from vgyro_gui.workspace.terms import term_set_from

    t0, c0 = time.perf_counter(), time.process_time()
    rec = load_recording(path)
    t1 = time.perf_counter()
    analysis = analyze_recording(rec)
    t2, c2 = time.perf_counter(), time.process_time()
    terms = term_set_from(analysis, "range", recording=rec).terms
    fuse_input(fusion_input(rec), terms=terms)
    t3, c3 = time.perf_counter(), time.process_time()
    return {"read": t1 - t0, "analysis": t2 - t1, "fusion": t3 - t2, "total": t3 - t0,
            "fusion_cpu": c3 - c2, "total_cpu": c3 - c0}  # fmt: skip


def gui(path: Path, timeout_s: float = 600.0, idle_s: float = 0.0) -> dict[str, float]:
    """Open ``path`` in a window ``idle_s`` after it is shown (a user picking the file; the window loads
    the heavy libraries meanwhile, core.preload), until the Fusion tab's result (at most ``timeout_s``):
    each stage's wall time from the Open [s], and the process's CPU time for the fusion and the whole."""
    from PySide6.QtCore import QEventLoop, QTimer

    from vgyro_gui.gui.app import make_application
    from vgyro_gui.gui.main_window import MainWindow

    app = make_application()
    window = MainWindow()
    window.show()
    marks: dict[str, float] = {}
    loop = QEventLoop()
    if idle_s > 0:
        QTimer.singleShot(round(1000 * idle_s), loop.quit)
        loop.exec()
    window.workspace.recording_changed.connect(lambda _r: marks.setdefault("read", time.perf_counter()))

    def mark(key: str) -> None:  # called on the GUI thread (a slot)
        marks.setdefault(key, time.perf_counter())
        marks.setdefault(f"{key}_cpu", time.process_time())
        marks.setdefault(f"{key}_gui", time.thread_time())

    window.workspace.analysis_changed.connect(lambda _a: mark("analysis"))
    window.fusion_tab.fusion_finished.connect(lambda _r: (mark("fusion"), loop.quit()))
    progress_seen = []
    window.analyses.progress.connect(progress_seen.append)
    start, cpu0 = time.perf_counter(), time.process_time()
    window.open_file(str(path), remember=False)
    QTimer.singleShot(round(1000 * timeout_s), loop.quit)
    loop.exec()
    window.close()
    app.processEvents()
    return {
        "read": marks["read"] - start,
        "analysis": marks["analysis"] - marks["read"],
        "fusion": marks["fusion"] - marks["analysis"],
        "total": marks["fusion"] - start,
        "fusion_cpu": marks["fusion_cpu"] - marks["analysis_cpu"],
        "total_cpu": marks["fusion_cpu"] - cpu0,
        "fusion_gui_thread": marks["fusion_gui"] - marks["analysis_gui"],
        "progress_reports": float(len(progress_seen)),
        "analyses": float(window.workspace.analyses),
    }


def in_fresh_process(step: str, path: Path, idle_s: float = 0.0) -> dict[str, float]:
    """``serial_core(path)`` or ``gui(path, idle_s=idle_s)`` in a Python process of its own, as a user
    meets them: nothing imported, nothing cached (the AVAR correlation, the compiled kernels' first
    load), the disk caches as they are."""
    argv = [sys.executable, __file__, "--step", step, "--path", str(path), "--idle", str(idle_s)]
    done = subprocess.run(argv, capture_output=True, text=True, check=True, timeout=1200)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=8.0)
    parser.add_argument(
        "--runs", type=int, default=3, help="windows measured each way, alternating (the medians are printed)"
    )
    parser.add_argument("--step", choices=("core", "gui"), help=argparse.SUPPRESS)  # one fresh process's
    parser.add_argument("--path", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--idle", type=float, default=0.0, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.step:
        print(json.dumps(serial_core(args.path) if args.step == "core" else gui(args.path, idle_s=args.idle)))
        return
    with tempfile.TemporaryDirectory() as folder:
        path = make_recording(args.hours, Path(folder))
        size_mb, load = path.stat().st_size / 1e6, os.getloadavg()[0]
        print(f"{args.hours:g} h x 3 gyros at 100 Hz: {size_mb:.0f} MB; load {load:.1f}")
        runs: dict[str, list[dict[str, float]]] = {"window": [], "at_once": [], "core": []}
        speeds = []  # the yardstick's median CPU time just before each window (ms): the machine's speed then
        for _ in range(args.runs):  # alternating: the machine's changes reach each way alike
            speeds.append(float(np.median(yardstick_run(YARDSTICK_S))))
            runs["window"].append(in_fresh_process("gui", path, idle_s=IDLE_S))
            runs["at_once"].append(in_fresh_process("gui", path))
            runs["core"].append(in_fresh_process("core", path))
    window, at_once, core = (medians(runs[way]) for way in ("window", "at_once", "core"))
    print(
        f"each in a fresh process, {args.runs} run(s) each way, medians; GUI: opened {IDLE_S:g} s after the "
        "window is up (at once: vgyro gui FILE)"
    )
    for key in ("read", "analysis", "fusion", "total"):
        print(
            f"{key:>9}: GUI {window[key]:7.2f} s (at once {at_once[key]:6.2f})"
            f"   core serially {core[key]:7.2f} s"
        )
    for key in ("fusion_cpu", "total_cpu"):
        print(
            f"{key:>9}: GUI {window[key]:7.2f} s (at once {at_once[key]:6.2f})"
            f"   core serially {core[key]:7.2f} s   (CPU of the process)"
        )
    print(f"the GUI thread's own CPU during the fusion: {window['fusion_gui_thread']:.2f} s")
    print(
        f"analyses run by the window: {window['analyses']:.0f}; "
        f"progress reports: {window['progress_reports']:.0f}"
    )
    for way in ("window", "at_once"):
        totals = [run["total"] for run in runs[way]]
        met = sum(total <= BUDGET_S for total in totals)
        shown = ", ".join(f"{total:.2f}" for total in totals)
        print(f"{way:>9}: totals {shown} s; within the {BUDGET_S:g} s budget in {met} of {len(totals)}")
    print(
        f"the machine's yardstick before each window (machine_yardstick.py, {YARDSTICK_S:g} s: the median "
        f"CPU time of a fixed piece of work, higher on a slower machine): "
        f"{', '.join(f'{ms:.2f}' for ms in speeds)} ms"
    )
    ratio, load = window["total"] / core["total"], os.getloadavg()[0]
    print(f"ratio GUI / core serially (total, medians): {ratio:.2f}; load {load:.1f}")
    assert np.isfinite(window["total"])


def medians(runs: list[dict[str, float]]) -> dict[str, float]:
    """Each figure's median over ``runs``."""
    return {key: float(np.median([run[key] for run in runs])) for key in runs[0]}


if __name__ == "__main__":
    main()
