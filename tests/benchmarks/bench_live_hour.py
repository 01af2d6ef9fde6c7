"""Benchmark: a simulated 24-gyro board at 1 kHz into the whole window for ``--minutes`` (issue 32, item 5).

    xvfb-run -a -s "-screen 0 1600x1200x24" .venv/bin/python tests/benchmarks/bench_live_hour.py \
        [--minutes 60] [--report-s 60] [--off analyses] [--off fusion]

The simulated board (the MIMU4444 frame description: 24 int16 gyros and 24 accelerometers, the paper's
three gyros' noise repeated) is ``vgyro serve-sim`` in a process of its own, as a real board would be
(``acquisition.simulated_device``: a real pseudo-terminal from ``os.openpty``, never the machine's own
device nodes; in the window's process its per-frame encoding took the GIL from the window, and its lock,
held while it caught up, stalled any thread that asked for its counters). The window opens the port
like a serial device (since round 11 read by a process of its own, ``acquisition.port_drain``, into a
shared-memory ring that the window's reader thread parses), with everything on that the
issue names: the Acquisition tab shown and drawing all 24 gyros, recording to a CSV file, the Allan tab
following the live recording (its analysis recomputed on the newest frames whenever the last one is
done) and live fusion of all 24 gyros. Live fusion needs the models of a run on this device: the window
first opens and fuses 20 s of the same board simulated at 1 kHz (``commands.simulate``), then the
stream starts. ``--off analyses`` / ``--off fusion`` leave that part off, to see what it costs the
redraw.

Printed every ``--report-s`` seconds and at the end: frames read, lost (dropped on the way: the reader's
sequence gaps, the device's overflows), recorded; the resident memory (psutil RSS, MB) and its growth
after the first quarter of the run (flat: the ring buffer, the histories and the live windows are
preallocated); the CPU of the window's process (all threads: reader, recorder, workers, GUI) in % of
one core, the board's, the port-draining child's and the live analyses' process apart; the redraw
of the Acquisition tab's 24 gyros, GUI thread, median and p95 (ms): the plots' ``redraw``
(decimation, ``setData``) plus the paint that follows it, so one redraw as the operator sees it
(target 16 ms), with the GUI thread's CPU time in it and the time it waited for a core (Linux's
schedstat); the live fusion's samples fused and the live analyses completed.

Measured (round 9, ``--minutes 50``, load 14-20 then 6-7): 166,514 frames lost, all before minute 34;
redraw median 62-122 ms (wall only then).

Measured (round 10, ``--minutes 60``, one run, 12:46-13:46 UTC, commit fa09367: the reader's 10 ms
reads, live fusion not drawn while hidden, the live analyses paced to half of the time; not yet the gap
scrolling nor the reader's catch-up reads, which came after), on the same 2 cores as three other
sessions' jobs (overnight fuse runs, test suites): load 6.2-9.8 over minutes 1-32, 2.6-6.9 after (median
6.6). Frames read 3,286,158, recorded 3,286,087 (the last 71 read after the recording stopped);
**262,235 lost**: 261,700 in minutes 1-30 at load 6-10 (the window's process got 35-58 % of a core), 535
more in minute 33 at load 4-5, none from minute 33 to the end; the board overflowed 312,348. RSS 883 MB
at the first report, 1,422 MB at most, 1,132-1,133 MB from minute 33 to the end. CPU of the window 48 %
of a core on average (GUI thread 13, reader 6, recorder 4, live fusion 11, the live analyses' workers
14), the board 20 %. Redraw of the 24 gyros: wall median 56.4 ms, p95 322 ms; GUI-thread CPU median 12.3
ms, p95 32.1 ms (18,050 redraws); with frames lost (a gap in view, every redraw painted whole) CPU 20-31
ms, once the load fell (minutes 31-60) wall 28-68 ms, CPU 9-13 ms. 55 live analyses (paced), 3,547,987
samples fused live.

Measured (round 11, ``--minutes 1 --report-s 20``, a trial of the final code's port drain, load 8-9):
52,289 frames read, 0 dropped, 0 bytes lost to the ring, 0 reader restarts; the window's process 34 %
of a core (GUI thread 7, reader 4, recorder 2, live fusion 7, the live analyses 14), the board 15 %,
the draining child 0.9 %; redraw wall median 76 ms (p95 219: the load), CPU median 6.7 ms (p95 9.9).
The hour on the final code: ``/work/notes/r11/live-hour-60min.txt`` and the round's note.

Measured (round 13, ``--minutes 60 --report-s 300``, quiet machine, load median 2.2, after the benchmarks'
waits moved from ``QTest.qWait``, which holds the GIL in its sleeps, to an event loop): 3,600,228 frames
read, **0 dropped**, 0 bytes lost to the ring, 1 parse error, 3,600,217 rows recorded; RSS 1,106 MB at the
first report, 1,236 MB at most, 1,188 MB at the end (-63 MB/h after the first quarter); the window 90 % of
a core (GUI thread 20, reader 10, recorder 6, live fusion 20, live analyses 34), the board 21 %, the
drain 3.5 %; redraw wall median 31.2 ms, p95 120.8 ms, CPU median 11.5 ms, p95 20.7 ms (25,555
redraws); 212 live analyses, 3,600,205 samples fused live. That hour ran before the ring's copy moved
off the GUI thread and the Allan plot's curves were updated in place.

Measured (round 13, ``--minutes 5``, commit 447749d, load median 3.1): redraw wall median 41.5 ms (p95
181.2), of which the GUI thread's CPU 14.9 (p95 25.1) and its wait for a core 17.3 (p95 68.2): on these
2 cores the largest part of the wall time is the machine's cores, busy with the window's other threads
(113 % of a core: live fusion 32, live analyses 46), the board (24 %) and the X server; the rest (~9
ms) is the GIL and the X server's replies. With the live analyses at nice 10 (a0c3cbf, reverted): wall
40.5 (p95 129.8), core wait 15.8 (p95 43.1), 15 analyses in 5 minutes against 19. Five-minute runs of
the same code differ by 28-43 ms in the wall median.

Measured (round 13, ``--minutes 30 --report-s 300``, the round's final code a3259d3, load median 3.4):
1,800,137 frames read, 0 dropped, 0 bytes lost, 1,800,121 rows recorded; RSS 1,005 MB at the first
report, 1,134 MB from minute 15 to the end; the window 100 % of a core (GUI thread 19, reader 9,
recorder 7, live fusion 30, live analyses 35), the board 23 %; redraw wall median 35.4 ms (p95 141.1),
CPU 14.7 (p95 24.1), wait for a core 12.2 (p95 54.8), 13,293 redraws; 99 live analyses.

Measured (round 14, ``--minutes 30 --report-s 300``, commit fb10201: the live fusion latched from short
blocks and fed a redraw period at a time, the live analyses in a process of their own at nice 19 on one
core; load median 2.6): 1,800,414 frames read, 0 dropped, 0 bytes lost, 1,800,390 rows recorded; RSS
1,024 MB at the first report, 1,154 MB from minute 15 to the end; the window 64 % of a core (GUI thread
19, reader 9, recorder 7, live fusion 8, the rest 22), the live analyses' process 45 %, the board 23 %,
the drain 4.2 %, Xvfb 0.7 %; redraw wall median 17.7 ms (p95 45.8), CPU 11.0 (p95 16.3), wait for a core
4.9 (p95 22.3), 13,451 redraws; by report: 25.2 ms in minutes 0-5 (the live fusion's gain not yet
converged), 16.5-17.6 ms in minutes 5-30; 172 live analyses. With ``--off analyses`` (5 minutes, the
analyses in the window otherwise): 15.8 ms (p95 27.2) in minutes 2.5-5.

Measured (round 15, ``--minutes 60 --report-s 300``, commit c091ece: the live analyses' process in
Linux's idle class, the coefficient table measured once a refresh, the Allan tab's comparison and array
summary drawn when shown; load median 1.2): 3,600,123 frames read, **0 dropped**, 0 parse errors, 0
bytes lost to the ring, 3,600,113 rows recorded; RSS 899 MB at the first report, 1,083-1,086 MB from
minute 15 to the end (+4 MB/h after the first quarter); the window 38 % of a core (GUI thread 14,
reader 9, recorder 6, live fusion 5, the rest 4: the array summary's checks of each live analysis
were most of round 14's 22), the live analyses' process 43 %, the board 22 %, the drain 3.9 %; redraw
wall **median 13.5 ms** (p95 24.7), CPU 9.6 (p95 14.1), wait for a core 1.6 (p95 7.7), 27,930
redraws; by report 16.5 ms in minutes 0-5 (the live fusion not yet latched), 11.3-16.1 in minutes
5-60; 360 live analyses. A 10-minute run of the same code: 12.2 ms (p95 24.3), wait 1.4 (p95 8.6).

Round 16: the simulated board takes a fifth to a quarter of a core of the same 2 cores, where a real
board costs the host nothing. ``--board-nice 10`` (the board at nice 10; default 0, as before), 3-minute
runs in ABBA order on a slow machine (load 2-3.4; GUI-thread CPU 10-14 ms a redraw against round 15's
9.6): redraw wall median 27.8 and 17.1 ms with the board at nice 10, 30.6 and 31.9 without; the wait for
a core 7.5 and 3.5 against 11.8 and 11.3 (p95 23.3 and 15.1 against 33.6 and 32.5); 0 frames dropped
and 0 board overflows in all four. So part of the GUI thread's wait is the simulator's own CPU.

Measured (round 17, ``--minutes 60 --report-s 300 --board-nice 10``, 12:37-13:38 UTC, the code of round 16's
end, 2267675; load median 1.2): 3,599,651 frames read, **0 dropped**, 0 parse errors, 0 bytes lost, 3,599,639
rows recorded, the board 0 overflows; RSS 999 MB at the first report, 1,116-1,119 MB from minute 15 (one
report, minute 40, 1,196), +4 MB/h after the first quarter; the window 35 % of a core (GUI thread 13, reader
8, recorder 6, live fusion 5), the live analyses' process 42 %, the board 20 %, the drain 3.1 %; redraw wall
**median 10.6 ms, p95 21.2** (round 15's hour, the board at nice 0: 13.5 / 24.7), CPU 7.9 / 13.3, wait for a
core 0.9 / 4.9 (1.6 / 7.7), 27,952 redraws; 416 live analyses. By report, minutes 5-60: wall p95 11.3-24.9 ms,
within 16 in 3 of 11, and it follows the machine's speed: the board, the same work at every report, took 15 %
of a core where the p95 was 11.3, 16-18 % where it was 14.5-16.3, 21-23 % where it was 19.5-24.9. The GUI
thread's CPU, p95 over median, is the machine's own spread on any fixed piece of work
(``machine_yardstick.py``, since round 17 printed at the end of each run): 1.65 for the redraw in minutes
20-25, 1.68 for the yardstick run beside it (n = 5,000) in minutes 22-31.
"""

from __future__ import annotations

import argparse
import atexit
import faulthandler
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import psutil
from machine_yardstick import Yardstick, spread
from PySide6.QtTest import QTest
from qt_wait import wait_ms

from vgyro_gui.acquisition.live_session import SourceChoice
from vgyro_gui.commands.simulate import write_simulation
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET
from vgyro_gui.gui.acquisition.live_plots import LivePlots
from vgyro_gui.gui.app import make_application

RATE_HZ = 1000.0
GYROS = 24
DESCRIPTION = "resources/frames/mimu4444.toml"
#: the recording the live fusion's models come from: 20 s of the same board
FUSION_SAMPLES = 20_000


def runqueue_wait_s() -> float:
    """Seconds the calling thread has spent runnable but waiting for a core (Linux's schedstat)."""
    with open("/proc/thread-self/schedstat", encoding="ascii") as stat:
        return int(stat.read().split()[1]) * 1e-9


class RedrawClock:
    """The GUI-thread time of each redraw of the live plots: ``redraw`` (ms) plus the paint after it,
    as wall time (what the operator waits: it includes the time the thread waited for a core or for
    the GIL) in :attr:`times`, as the GUI thread's own CPU time in :attr:`cpu_times` (the work
    itself, whatever the machine's load), and as the part of the wall time the thread was runnable
    but had no core in :attr:`core_waits` (the rest of wall - CPU is the GIL, the X server, I/O)."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.cpu_times: list[float] = []
        self.core_waits: list[float] = []
        self._pending = 0.0
        self._pending_cpu = 0.0
        self._pending_wait = 0.0

    def install(self) -> None:
        """Wrap ``LivePlots.redraw`` and ``LivePlots.paintEvent`` (before any window is made)."""
        redraw, paint = LivePlots.redraw, LivePlots.paintEvent
        clock = self

        def timed_redraw(plots: LivePlots) -> None:
            start, start_cpu, start_wait = time.perf_counter(), time.thread_time(), runqueue_wait_s()
            redraw(plots)
            clock._pending += time.perf_counter() - start
            clock._pending_cpu += time.thread_time() - start_cpu
            clock._pending_wait += runqueue_wait_s() - start_wait

        def timed_paint(plots: LivePlots, event) -> None:
            start, start_cpu, start_wait = time.perf_counter(), time.thread_time(), runqueue_wait_s()
            paint(plots, event)
            clock.times.append((clock._pending + time.perf_counter() - start) * 1e3)
            clock.cpu_times.append((clock._pending_cpu + time.thread_time() - start_cpu) * 1e3)
            clock.core_waits.append((clock._pending_wait + runqueue_wait_s() - start_wait) * 1e3)
            clock._pending = clock._pending_cpu = clock._pending_wait = 0.0

        LivePlots.redraw = timed_redraw
        LivePlots.paintEvent = timed_paint

    def take(self) -> tuple[list[float], list[float], list[float]]:
        """The redraws since the last call: wall times, GUI-thread CPU times and core waits (ms)."""
        taken = self.times, self.cpu_times, self.core_waits
        self.times, self.cpu_times, self.core_waits = [], [], []
        return taken


#: the window's long-lived threads: name prefix, role
THREAD_ROLES = (("serial ", "reader"), ("recorder ", "recorder"), ("vgyro-live-fusion", "live fusion"))


def thread_cpu(process: psutil.Process) -> dict[str, float]:
    """CPU seconds so far of the window's long-lived threads, by role: the GUI thread (the main
    one), the serial reader, the recorder, the live fusion's filter thread."""
    roles = {os.getpid(): "GUI thread"}
    for thread in threading.enumerate():
        for prefix, role in THREAD_ROLES:
            if thread.name.startswith(prefix) and thread.native_id is not None:
                roles[thread.native_id] = role
    used: dict[str, float] = {}
    for thread in process.threads():
        role = roles.get(thread.id)
        if role is not None:
            used[role] = used.get(role, 0.0) + thread.user_time + thread.system_time
    return used


def fusion_file(folder: Path) -> Path:
    """20 s of the simulated board (the device's own noises) at 1 kHz, to fuse first."""
    path = folder / "board_minute.csv"
    noises = tuple(PAPER_PRESET[i % len(PAPER_PRESET)] for i in range(GYROS))
    write_simulation(path, "paper", FUSION_SAMPLES, RATE_HZ, 11, noises=noises)
    return path


def serve_board(nice: int = 0) -> tuple[subprocess.Popen, str]:
    """``vgyro serve-sim`` of the board at 1 kHz, at ``nice`` (``nice(1)``'s increment; 0: as this process),
    and its port's path (its first line on stdout)."""
    device = subprocess.Popen(
        [
            *(["nice", "-n", str(nice)] if nice else []),
            sys.executable,
            "-m",
            "vgyro_gui",
            "serve-sim",
            "--frame-spec",
            DESCRIPTION,
            "--rate",
            f"{RATE_HZ:g}",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # a run that fails (the window refusing the port, a timeout) leaves no board running: one left from
    # a failed run took a fifth of a core from every measurement after it for an hour (round 16)
    atexit.register(stop_board, device)
    return device, device.stdout.readline().strip()


def stop_board(device: subprocess.Popen) -> None:
    """Kill the board's process if it still runs (a run that ended normally stopped it already)."""
    if device.poll() is None:
        device.kill()
        device.wait(timeout=60)


def wait_until(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out: {what}")
        wait_ms(50)


def percentiles(times: list[float]) -> str:
    if not times:
        return "no redraws"
    return f"median {np.median(times):5.1f} ms, p95 {np.percentile(times, 95):5.1f} ms ({len(times)} redraws)"


def short_percentiles(times: list[float]) -> str:
    """Median/p95 of ``times`` (ms), for a report row."""
    return f"{np.median(times):5.1f}/{np.percentile(times, 95):5.1f}" if times else "    -/    -"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="length of the live run (default 60)")
    parser.add_argument("--report-s", type=float, default=60.0, help="seconds between reports")
    parser.add_argument(
        "--board-nice",
        type=int,
        default=0,
        help="run the simulated board at this nice increment (a real board costs the host no CPU)",
    )
    parser.add_argument(
        "--off",
        choices=("analyses", "fusion"),
        action="append",
        default=[],
        help="leave the live analyses or the live fusion off (what each costs the redraw; repeatable)",
    )
    args = parser.parse_args()
    faulthandler.register(signal.SIGUSR1)  # kill -USR1 <pid>: every thread's stack on stderr, the run goes on
    clock = RedrawClock()
    clock.install()
    process = psutil.Process()
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        os.environ["XDG_CONFIG_HOME"] = str(folder / "config")  # the window's QSettings: not the user's
        app = make_application()
        from vgyro_gui.gui.main_window import MainWindow

        window = MainWindow()
        window.resize(1600, 1000)
        window.show()
        QTest.qWaitForWindowExposed(window)
        fusion, allan, acquisition = window.fusion_tab, window.allan_tab, window.acquisition_tab
        window.open_file(str(fusion_file(folder)), remember=False)
        wait_until(lambda: fusion.last_run is not None, 900, "the fusion of the board's 20 s")
        print(
            f"fused {fusion.last_run.samples:,} x {len(fusion.last_run.names)} gyros at {RATE_HZ:g} Hz first"
        )
        window.show_tab("acquisition")
        device, port = serve_board(args.board_nice)
        board = psutil.Process(device.pid)
        board.cpu_percent(None)
        assert acquisition.connect_source(SourceChoice(port, rate_hz=RATE_HZ, frame_spec=DESCRIPTION))
        session = acquisition.session
        if session.source.drain_pid is None:
            raise SystemExit(f"the port is not drained by a process of its own: {session.source.problem}")
        reader = psutil.Process(session.source.drain_pid)  # the child that drains the port
        reader_start = reader.cpu_times()
        assert acquisition.start_recording(folder / "live.csv")
        allan.follow.setChecked("analyses" not in args.off)
        fusion.live_toggle.setChecked("fusion" not in args.off)
        analyses = []
        allan.noise_terms_changed.connect(lambda _payload: analyses.append(time.monotonic()))
        yardstick = Yardstick()  # the machine's own spread on a fixed piece of work, over the same minutes
        yardstick.start()
        start = time.monotonic()
        end = start + args.minutes * 60
        rss, all_times, all_cpu, all_waits, loads = [], [], [], [], []
        cpu_start, board_start = process.cpu_times(), board.cpu_times()
        threads_start = thread_cpu(process)
        next_report = start + args.report_s
        process.cpu_percent(None)
        print(
            " min   frames read   lost  recorded   RSS MB  CPU %  board %  load 1 min  redraw wall ms "
            "(median/p95)  redraw CPU ms  core wait ms  fused  analyses",
            flush=True,
        )
        while time.monotonic() < end:
            wait_ms(200)
            if time.monotonic() < next_report and time.monotonic() < end:
                continue
            next_report += args.report_s
            stats = session.stats()
            times, cpu_times, waits = clock.take()
            all_times += times
            all_cpu += cpu_times
            all_waits += waits
            memory = process.memory_info().rss / 1e6
            rss.append((time.monotonic() - start, memory))
            loads.append(os.getloadavg()[0])
            print(
                f"{(time.monotonic() - start) / 60:5.1f}  {stats.frames:12,}  "
                f"{stats.dropped:5d}  "
                f"{session.recorded_frames:8,}  {memory:7.0f}  {process.cpu_percent(None):5.0f}  "
                f"{board.cpu_percent(None):7.0f}  {loads[-1]:9.1f}  {short_percentiles(times)} "
                f"({len(times):4d})   {short_percentiles(cpu_times)}  {short_percentiles(waits)}  "
                f"{fusion.live.samples_fused:,}  "
                f"{len(analyses)}",
                flush=True,
            )
        wall = time.monotonic() - start
        yardstick_ms = yardstick.stop()
        cpu = process.cpu_times()
        threads_end = thread_cpu(process)
        reader_end = reader.cpu_times() if reader.is_running() else None  # replaced: reader_restarts
        analysis_pid = window.analyses.live_process_pid  # the live analyses' process, since its start
        analysis_cpu = sum(psutil.Process(analysis_pid).cpu_times()[:2]) / wall * 100 if analysis_pid else 0.0
        acquisition.stop_recording()
        acquisition.disconnect_source()
        stats = session.stats()
        board_end = board.cpu_times()
        board_cpu = (board_end.user + board_end.system - board_start.user - board_start.system) / wall * 100
        device.send_signal(signal.SIGTERM)
        _, sent = device.communicate(timeout=60)
        with open(folder / "live.csv", encoding="utf-8") as rows:
            recorded = sum(1 for line in rows if line[:1].isdigit() or line[:1] == "-")
        window.close()
        app.processEvents()
    used = (cpu.user + cpu.system - cpu_start.user - cpu_start.system) / wall * 100
    parts = {"analyses": "live Allan", "fusion": "live fusion"}
    on = " and ".join(label for part, label in parts.items() if part not in args.off) or "nothing live"
    print(f"{args.minutes:g} min of {GYROS} gyros at {RATE_HZ:g} Hz through a pty, recording, {on} on:")
    print(
        f"  frames read {stats.frames:,}, dropped {stats.dropped}, parse errors {stats.parse_errors}, bytes "
        f"lost to a full ring {stats.lost_bytes:,}, reader process restarts {stats.reader_restarts}; "
        f"rows in the recorded file {recorded:,}; the board: "
        f"{sent.strip().splitlines()[-1] if sent.strip() else '?'}"
    )
    print(
        f"  the stream spanned {stats.frames + stats.dropped:,} sequence numbers, each read or counted "
        "dropped (a board overflow within it is a drop); the board's other overflows came before the port "
        f"was opened ({stats.flushed_bytes:,} bytes flushed and {stats.backlog_frames:,} backlog frames "
        "thrown away at the connection) or after it was closed, into no reader"
    )
    quarter = [m for t, m in rss if t >= wall / 4]
    growth = (quarter[-1] - quarter[0]) / max(1e-9, rss[-1][0] - wall / 4) * 3600 if len(quarter) > 1 else 0.0
    print(
        f"  memory (RSS): {rss[0][1]:.0f} MB at the first report, {max(m for _, m in rss):.0f} MB at most, "
        f"{rss[-1][1]:.0f} MB at the end; after the first quarter {growth:+.0f} MB/h"
    )
    reader_cpu = (
        (reader_end.user + reader_end.system - reader_start.user - reader_start.system) / wall * 100
        if reader_end is not None
        else float("nan")
    )
    print(
        f"  CPU of the window's process: {used:.0f} % of one core on average (the board's: "
        f"{board_cpu:.0f} %, the process draining the port: {reader_cpu:.1f} %, the live analyses' "
        f"process at nice 19: {analysis_cpu:.0f} %)"
    )
    shares = {role: (threads_end[role] - threads_start.get(role, 0.0)) / wall * 100 for role in threads_end}
    rest = used - sum(shares.values())
    print(
        "  of which (% of one core): "
        + ", ".join(f"{role} {share:.0f}" for role, share in shares.items())
        + f", the rest (the ring's copies, the fits' and drawing workers, BLAS) {rest:.0f}"
    )
    print(
        f"  machine load (1-min average at the reports): min {min(loads):.1f}, median "
        f"{np.median(loads):.1f}, max {max(loads):.1f}; at the end (1, 5, 15 min): "
        f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    print(
        f"  redraw of the 24 gyros (redraw + paint, GUI thread), wall: {percentiles(all_times)} (target 16)"
    )
    print(f"  the same, the GUI thread's CPU time: {percentiles(all_cpu)}")
    print(f"  the same, the GUI thread runnable with no core free: {percentiles(all_waits)}")
    ratio = np.percentile(all_cpu, 95) / np.median(all_cpu) if all_cpu else float("nan")
    print(
        f"  the redraw's CPU p95/median {ratio:.2f}; the machine's yardstick (one fixed piece of work every "
        f"0.1 s at idle priority, machine_yardstick.py), its CPU time: {spread(yardstick_ms)}"
    )
    print(
        f"  live fusion: {fusion.live.samples_fused:,} samples fused; "
        f"live analyses completed: {len(analyses)}"
    )
    lost = stats.dropped
    print("no frame lost:", "yes" if lost == 0 else f"NO ({lost})")
    return 0 if lost == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
