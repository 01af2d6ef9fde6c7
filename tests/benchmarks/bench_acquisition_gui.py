"""Benchmark of the live Acquisition tab under Xvfb (a script, not collected by pytest).

    xvfb-run -a .venv/bin/python tests/benchmarks/bench_acquisition_gui.py [--minutes 1] [--cpu-seconds 20]
        [--gyros N [--shown K]] [--rate HZ] [--size WxH]

``--minutes 0`` skips the long run (3. below; it was 10 min by default, now 1). ``--rate`` (default 100 Hz)
is the simulated array's, ``--size`` (default 1280x760) the tab's. The redraws are timed as wall time
(what the operator waits) and as the GUI thread's CPU time (the work, whatever else the machine runs).

``--gyros N`` (default 3) streams N int16 gyros from a frame description (the MIMU4444 layout when
N = 24, its 24 accelerometer channels too) and draws the first K of them (default all: overlaid in
one plot beyond 4).

1. Redraw with one hour held: the ring buffer is pre-filled with 360,000 x 3 frames (t from -3600 s),
   then the simulated array streams into it from ``vgyro serve-sim``, a process of its own as a real
   board is (until round 10 the tab's built-in device, in the window's process: its per-frame
   encoding at 1 kHz x 24 took the GIL from the redraws), the port drained by the reader's own
   process (``acquisition.port_drain``). One redraw = the tab's timer tick (pull the new frames,
   the frames in view peak-decimated to the plot's pixels, setData, follow the newest 60 s) plus a
   synchronous repaint of the plots. Anchor, same run: the whole hour handed to a pyqtgraph
   ``PlotDataItem`` per gyro, in the same plots and pens, with pyqtgraph's own clip-to-view and
   peak downsampling on.
   Target: p95 within 16 ms (issue 32), wall and GUI-thread CPU.
2. CPU of the window's process (GUI, reader; the board's process apart) at steady state in that
   default view, psutil over ``--cpu-seconds``. Target: under 25 % of one core.
3. ``--minutes`` at 100 Hz from the simulated array, through its pseudo-terminal, while the analysis
   the Allan tab runs (``core.analysis.analyze_recording``: Allan deviation + noise fit) is computed
   again and again on the workspace's live recording. Target: zero dropped frames.

Measured (round 6, ``--gyros 24 --minutes 0.05 --cpu-seconds 15``, one run after another on a
machine whose speed drifted by half during the session): redraw median 21.2-22.6 ms before the
curves' image (``gui.acquisition.curve_image``), then 12.4, 12.6, 17.3, 16.4, 16.8 ms, and on the
final code, the machine quieter, 10.6 and 11.7 ms (p95 16-17.5); the anchor 7.6-10.2 times slower in
the same runs (4.2-5.4 before); CPU 19.7-26.2 %, then 23.5 % twice and 15.3-15.5 % on the final code
(the numbers refreshed at 2.5 Hz). Three gyros: 13.3-13.6 ms, CPU 19.8-23.9 %.

Measured (round 10, ``--gyros 24 --rate 1000 --minutes 0 --cpu-seconds 10``, the machine quiet, load
1.6-1.7): ``--size 1280x760`` redraw wall median 9.5 ms (p95 19.9), CPU 5.1 ms (p95 9.3); ``--size
1600x960`` wall 14.5 ms (p95 28.7), CPU 8.4 ms (p95 13.2); before this round's drawing changes, at load
4-5: wall 24.2 / 49.7 ms, CPU 9.8 / 12.2 ms. The anchor 13-16 times slower.

Measured (round 11, the same command, the board now ``serve-sim`` in a process of its own and the port
drained by the reader's child; the machine shared with three other sessions' test suites and fuse runs,
load 6-8): ``--size 1280x760`` wall median 38.0 ms (p95 69.5), CPU 7.8 ms (p95 13.6); ``--size
1600x960`` wall 62.7 ms (p95 133), CPU 15.3 ms (p95 23.5); the window's process 18.5 and 21.0 % of
one core, the board's 27 and 22 %; the anchor 27 and 15.5 times slower. At that load the wall time is
the wait for a core, not the work: not comparable with round 10's quiet-machine figures. cProfile of
300 redraws at 1600x960 on the GUI thread's CPU time (same load): the bottom axis made again at every
scroll (pyqtgraph's ``AxisItem.generateDrawSpecs``: ~60 text measurements a redraw) 31 %, the curves'
image (scrolled; one whole image painted in 300) 20 %, the rest mostly Qt's own painting. Timed
without the profiler (GUI-thread CPU, 300 redraws at 1600x960, load 8.8): 12.8 ms median, p95 15.8, of
which the bottom axis's specs 2.3 ms (p95 3.3), the redraw's own decimation and setData 2.8 ms.
Again at 16:25 UTC, load 1.9-2.6 (still both cores busy): 1280x760 wall median 10.4 ms (p95 20.7), CPU
5.8 (p95 10.5), the window 19.7 % of a core; 1600x960 wall 13.9 (p95 27.0), CPU 8.7 (p95 14.3), the
window 27.3 %; the board 29-32 %; the anchor 18.5 and 19.2 times slower. The CPU p95 is within 16 ms
at both sizes; the wall p95 is not (the GUI thread waits for a core, or for the GIL: the reader's
parse every 10 ms, the live analyses in the whole window).

Measured (round 12, the same command, the machine shared with three other sessions, load 4-9 on 2
cores; "base" is round 11's code run with this script in the same minutes, interleaved): the time
axis laid out once per strip (``gui.acquisition.time_axis``: its paint 1.9 -> 0.6 ms at 1600 px),
plots without context menus, connect off the GUI thread (``gui.acquisition.session_starter``).
GUI-thread CPU per redraw, median / p95: 1280x760 base 8.28 / 13.61 ms, now 7.19 / 10.32 (load 7-8);
1600x960 base 11.31 / 16.23 and 11.64 / 16.78, now 8.30 / 11.66, 7.31 / 11.19, 8.50 / 12.09 (load
5-8); at load 4.4, 1280x760 5.18 / 7.04. Wall median / p95 at the same loads: 1280x760 base 43.2 /
82.3, now 38.8 / 66.5 (14.5 / 24.1 at load 4.4); 1600x960 base 61.9 / 96.0, now 44.7 / 81.6. The CPU
p95 is within 16 ms at both sizes, the wall p95 is not on this machine. What the wall time waits
for, measured (1280x760, load 5.3-5.9, 80 redraws a phase, alternating): with the reader thread
idle (the board streaming, the drain child reading, the window's thread taking nothing) wall median
8.4-23 ms, p95 14-35, against 21-38 and 52-75 with it parsing, the CPU the same (6.3 ms): a reader
holding the GIL when the machine preempts it holds up the GUI thread, so the wall p95 within 16 ms
needs the frames parsed outside the window's process (the drain child), not less drawing. Connect:
the GUI thread's longest silence was the whole connect before (2.9-6.1 s here: the child imports
this script's modules again, as ``__mp_main__``; the ``vgyro`` script's are lighter), now 0.37-1.1
s, all of it the plots made again for 24 gyros (66 ms of CPU; the rest the wait for a core).

Round 13: the waits between redraws are an event loop's (``qt_wait.wait_ms``): ``QTest.qWait``, used
until then, holds the GIL through its sleeps in PySide6 6.12.1, so the reader parsed only while this
script was not waiting, and then in the redraw's time. On another, quiet machine (load 0.3-0.6), at
1280x760, the same minutes: with ``QTest.qWait`` wall median 7.51 ms, p95 9.84, CPU 6.24 / 8.03, the
window 15.5 % of a core; with the event loop wall 7.95 / 10.57, CPU 6.59 / 8.75, the window 19.1 % (it
now parses every frame as it comes, 30,393 frames against 28,076 in the 10 s). Within 16 ms either way.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import psutil
import pyqtgraph as pg
from PySide6.QtCore import QTimer
from PySide6.QtTest import QTest
from qt_wait import wait_ms

from vgyro_gui.acquisition.live_session import SourceChoice
from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.gui.acquisition import tab as acquisition_module
from vgyro_gui.gui.acquisition.tab import AcquisitionTab
from vgyro_gui.gui.app import make_application
from vgyro_gui.gui.workers import TaskRunner

#: frames pre-filled into the ring buffer: its whole capacity (an hour at 100 Hz, 6 min at 1 kHz)
HOUR = 360_000
#: gyros, gyros drawn, frame rate (Hz), the tab's size (px): set by the command line
CHANNELS = {"gyros": 3, "shown": None, "rate_hz": 100.0, "size": (1280, 760)}
DESCRIPTION = "resources/frames/mimu4444.toml"


def connect(tab: AcquisitionTab, ring: RingBuffer | None = None, port: str | None = None) -> bool:
    """The simulated array (the built-in 3 gyros, or the 24-gyro description) on ``port`` (a board
    served by another process), or the tab's own built-in device when None; then the picker."""
    description = None if CHANNELS["gyros"] == 3 else DESCRIPTION
    ok = tab.connect_source(SourceChoice(port, rate_hz=CHANNELS["rate_hz"], frame_spec=description), ring)
    if CHANNELS["shown"] is not None:
        tab.channel_picker.set_selected(range(CHANNELS["shown"]))
    return ok


def serve_board() -> tuple[subprocess.Popen, str]:
    """``vgyro serve-sim`` of the simulated array (its format and rate), and its port's path: a board
    in a process of its own, as a real one is (in the window's process, its per-frame encoding took
    the GIL from the redraws: a fifth of a core at 1 kHz x 24)."""
    description = [] if CHANNELS["gyros"] == 3 else ["--frame-spec", DESCRIPTION]
    command = [sys.executable, "-m", "vgyro_gui", "serve-sim", "--rate", f"{CHANNELS['rate_hz']:g}"]
    board = subprocess.Popen(
        [*command, *description], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    return board, board.stdout.readline().strip()


def make_tab() -> AcquisitionTab:
    tab = AcquisitionTab()
    tab.resize(*CHANNELS["size"])
    tab.show()
    QTest.qWaitForWindowExposed(tab)
    return tab


def wait_until(condition, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise SystemExit("timed out")
        wait_ms(20)


def prefilled_ring() -> RingBuffer:
    n = CHANNELS["gyros"]
    ring = RingBuffer(HOUR, n)
    rates = simulate_array([PAPER_PRESET[i % 3] for i in range(n)], HOUR, CHANNELS["rate_hz"], seed=1)
    t = (np.arange(HOUR) - HOUR) / CHANNELS["rate_hz"]
    ring.write(t, time.monotonic() + t, np.arange(HOUR) - HOUR, rates)
    return ring


def anchor_curves(tab: AcquisitionTab, on: bool) -> list[pg.PlotDataItem]:
    """The anchor's curves (``on``): a ``PlotDataItem`` per gyro drawn, in the tab's plots and with
    its pens, pyqtgraph's own clip-to-view and peak downsampling on; the tab's curves hidden
    meanwhile. ``on`` False: the anchor's curves removed, the tab's shown again."""
    curves = []
    for plot, bundle in zip(tab.plots.plots, tab.plots.bundles):
        bundle.setVisible(not on)
        for item in [item for item in plot.items if isinstance(item, pg.PlotDataItem)]:
            plot.removeItem(item)
        for pen in bundle.pens if on else ():
            curve = plot.plot(pen=pen)
            curve.setSkipFiniteCheck(True)  # as the tab's own curves were before
            curve.setDynamicRangeLimit(None)
            curve.setClipToView(True)
            curve.setDownsampling(auto=True, method="peak")
            curves.append(curve)
    return curves


def whole_hour_tick(tab: AcquisitionTab, curves: list[pg.PlotDataItem]) -> None:
    """The anchor: the same redraw, but the whole hour handed to pyqtgraph (its own clip-to-view and
    peak downsampling do the rest), as a plain ``setData`` per curve and timer tick would."""
    history, plots = tab.history, tab.plots
    history.pull(tab.session.ring)
    x1 = float(history.t[-1])
    plots.plots[0].setXRange(x1 - plots.window_s, x1, padding=0.0)
    for i, curve in zip(plots.columns, curves):
        curve.setData(history.t, history.rates[:, i])


def time_redraws(tab: AcquisitionTab, count: int, tick) -> tuple[list[float], list[float]]:
    """Wall and GUI-thread CPU ms of ``count`` redraws (tick + synchronous repaint), frames arriving
    in between."""
    times, cpu_times = [], []
    for _ in range(count):
        wait_ms(33)
        start, start_cpu = time.perf_counter(), time.thread_time()
        tick()
        tab.plots.viewport().repaint()
        times.append((time.perf_counter() - start) * 1e3)
        cpu_times.append((time.thread_time() - start_cpu) * 1e3)
    return times, cpu_times


def load() -> str:
    """The machine's load (1-min average, and its cores): the wall times wait for a core beyond it."""
    return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def summary(timed: tuple[list[float], list[float]]) -> str:
    times, cpu_times = timed
    p95 = float(np.percentile(times, 95))
    return (
        f"median {statistics.median(times):6.2f} ms, p95 {p95:6.2f} ms, max {max(times):6.2f} ms; "
        f"CPU median {statistics.median(cpu_times):5.2f}, p95 {np.percentile(cpu_times, 95):5.2f} ms "
        f"({load()})"
    )


def timed_connect(tab: AcquisitionTab, ring: RingBuffer, port: str) -> None:
    """:func:`connect`, timed, with the GUI thread's longest silence meanwhile (a 10 ms timer's
    longest gap: the reader's process starts off the GUI thread, ``gui.acquisition.session_starter``)."""
    ticks = [time.perf_counter()]
    timer = QTimer()
    timer.setInterval(10)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    assert connect(tab, ring, port)
    ticks.append(time.perf_counter())
    timer.stop()
    silence = max(np.diff(ticks)) * 1e3
    print(
        f"connect: {ticks[-1] - ticks[0]:.2f} s, the GUI thread's longest silence {silence:.0f} ms ({load()})"
    )


def bench_redraw_and_cpu(cpu_seconds: float) -> None:
    tab = make_tab()
    tab.timer.setInterval(10_000)  # the loop below drives the redraws
    board, port = serve_board()
    timed_connect(tab, prefilled_ring(), port)
    wait_until(lambda: tab.session.ring.total_written > HOUR + 100, 20)
    tab._tick()
    held = len(tab.history)
    x0, x1 = tab.plots.visible_range()
    print(
        f"held {held:,} frames x {CHANNELS['gyros']} ({held / CHANNELS['rate_hz'] / 60:.1f} min), "
        f"view {x1 - x0:.1f} s, "
        f"{len(tab.plots.curves)} curves in {len(tab.plots.plots)} plot(s)"
    )

    def tab_redraw() -> None:  # the tab's timer tick, made to draw every time
        tab.history.pull(tab.session.ring)
        tab.plots.refresh()

    ours = time_redraws(tab, 150, tab_redraw)
    print(f"redraw, the tab (view decimated to px)   : {summary(ours)}   (target: p95 within 16 ms)")
    curves = anchor_curves(tab, True)
    anchor = time_redraws(tab, 50, lambda: whole_hour_tick(tab, curves))
    anchor_curves(tab, False)
    print(f"redraw, anchor: whole hour to setData    : {summary(anchor)}")
    ratio = statistics.median(anchor[0]) / statistics.median(ours[0])
    print(f"ratio anchor / tab (median)              : {ratio:.1f}x")
    tab._tick()

    tab.timer.setInterval(acquisition_module.REDRAW_INTERVAL_MS)
    process = psutil.Process()
    board_process = psutil.Process(board.pid)
    wait_ms(2000)
    draws_before = tab.plots.draws
    ticks = []
    tab.timer.timeout.connect(lambda: ticks.append(1))
    process.cpu_percent(None)
    board_process.cpu_percent(None)
    start = time.perf_counter()
    wait_ms(int(cpu_seconds * 1000))
    cpu = process.cpu_percent(None)
    board_cpu = board_process.cpu_percent(None)
    wall = time.perf_counter() - start
    draws = tab.plots.draws - draws_before
    stats = tab.session.stats()
    print(
        f"CPU at steady state (1 h held, last 60 s shown) over {wall:.1f} s: {cpu:.1f} % of one core "
        f"(target < 25 %; the board's process {board_cpu:.1f} %); timer {len(ticks) / wall:.1f} Hz, "
        f"redraws {draws / wall:.1f} Hz (one per bin of new data); frames {stats.frames:,}, "
        f"dropped {stats.dropped}"
    )
    tab.shutdown()
    tab.close()
    board.send_signal(signal.SIGTERM)
    board.communicate(timeout=60)


def bench_long_run(minutes: float) -> bool:
    tab = make_tab()
    runner = TaskRunner()
    latest = []
    done = []
    runner.finished.connect(lambda result: done.append(result))
    runner.failed.connect(lambda message: print("analysis failed:", message, file=sys.stderr))

    def analyse(recording) -> None:
        latest[:] = [recording]
        if not runner.running:  # like the Allan tab: recompute on the newest data when free
            runner.submit(
                lambda progress, rec=recording: analyze_recording(rec, AnalysisSettings(), progress)
            )

    tab.workspace.live.recording_changed.connect(analyse)
    ticks = []
    tab.timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    assert connect(tab)
    session = tab.session
    start = time.monotonic()
    end = start + minutes * 60
    next_report = start + 60
    while time.monotonic() < end:
        wait_ms(200)
        if time.monotonic() >= next_report:
            s = session.stats()
            print(f"  {(time.monotonic() - start) / 60:4.1f} min: frames {s.frames:,}, dropped {s.dropped}, "
                  f"analyses done {len(done)}", flush=True)  # fmt: skip
            next_report += 60
    tab.disconnect_source()
    runner.shutdown()
    stats = session.stats()
    sim = session.device.counters()
    gaps = np.diff(ticks) * 1e3
    print(
        f"{minutes:g} min at {CHANNELS['rate_hz']:g} Hz with analyze_recording running concurrently "
        f"({len(done)} analyses completed, last on {done[-1].samples if done else 0:,} samples):"
    )
    print(
        f"  frames read {stats.frames:,} of {sim.frames_sent:,} sent (the rest in flight at the stop); "
        f"dropped {stats.dropped}; "
        f"parse errors {stats.parse_errors}; device overflowed {sim.overflowed}, still queued {sim.queued}"
    )
    print(
        f"  GUI timer interval: median {np.median(gaps):.1f} ms, p99 {np.percentile(gaps, 99):.1f} ms, "
        f"max {gaps.max():.0f} ms"
    )
    tab.shutdown()
    tab.close()
    return stats.dropped == 0 and sim.overflowed == 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=1.0, help="long run, min (default 1; 0: none)")
    parser.add_argument("--cpu-seconds", type=float, default=20.0, help="CPU measurement length, s")
    parser.add_argument("--gyros", type=int, choices=(3, 24), default=3, help="gyros streamed")
    parser.add_argument("--shown", type=int, default=None, help="gyros drawn (default all)")
    parser.add_argument("--rate", type=float, default=100.0, help="frame rate, Hz (default 100)")
    parser.add_argument("--size", default="1280x760", help="the tab's size, WxH px (default 1280x760)")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    CHANNELS.update(gyros=args.gyros, shown=args.shown, rate_hz=args.rate, size=(width, height))
    with tempfile.TemporaryDirectory(prefix="vgyro-bench-settings-") as settings:
        os.environ["XDG_CONFIG_HOME"] = settings  # the tab's QSettings (the source chosen): not the user's
        make_application()
        bench_redraw_and_cpu(args.cpu_seconds)
        if args.minutes <= 0:
            return 0
        ok = bench_long_run(args.minutes)
    print("zero dropped frames:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
