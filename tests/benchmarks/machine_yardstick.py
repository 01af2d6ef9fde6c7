"""The machine's yardstick: how much the CPU time of one fixed piece of work varies on this machine.

    .venv/bin/python tests/benchmarks/machine_yardstick.py [SECONDS]

A benchmark's percentiles mix the code's own spread with the machine's: on the shared 2-core
machines here the same code's CPU time drifts by half between runs, and within a run a redraw's
p95 can be 1.6 times its median with no change in what it does. :func:`work` is always the same:
a pure-Python loop and 16 MB of array copies (the two kinds of work a redraw does: the interpreter
and memory), ~2 ms. Run every :data:`PERIOD_S` in a process of its own in Linux's idle
scheduling class, it takes only a core no one else wants, and its CPU time (the thread's own clock:
no waiting counted) says how fast the machine ran the same work at each moment: its p95 over its
median is the spread the machine alone gives a fixed piece of work. ``bench_live_hour`` runs it
beside the window (:class:`Yardstick`) and prints the two ratios side by side;
``bench_open_to_results`` runs it for a few seconds before each window (:func:`run`), a reading of
the machine's speed at that moment beside each total.

Measured (round 17, beside ``bench_live_hour``'s hour, load ~1.2-1.9, half the cores idle): 600 runs in
minutes 20-21, median 2.29 ms, p95 3.62, p95/median 1.58 (the redraw's GUI-thread CPU in minutes 15-20:
8.4 / 13.7 ms, 1.63); 5,000 runs in minutes 22-31, 1.95 / 3.28 ms, 1.68 (the redraw in minutes 20-25:
9.2 / 15.2, 1.65). In ``bench_live_hour --minutes 1``: the redraw 1.61, the yardstick 1.62.
"""

from __future__ import annotations

import atexit
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np

#: seconds between two runs of the work
PERIOD_S = 0.1
_SOURCE = np.ones(1 << 20, np.float32)
_TARGET = np.empty_like(_SOURCE)


def work() -> int:
    """The fixed piece of work: 20,000 steps of a Python loop, then four copies of a 4 MB array."""
    total = 0
    for i in range(20_000):
        total += i * i
    for _ in range(4):
        np.copyto(_TARGET, _SOURCE)
    return total


def spread(cpu_ms: list[float]) -> str:
    """Median, p95 (ms) and p95/median of ``cpu_ms``."""
    if not cpu_ms:
        return "no runs"
    median, p95 = float(np.median(cpu_ms)), float(np.percentile(cpu_ms, 95))
    return f"median {median:.2f} ms, p95 {p95:.2f} ms, p95/median {p95 / median:.2f} ({len(cpu_ms)} runs)"


class Yardstick:
    """:func:`work` every :data:`PERIOD_S` in a child process at idle priority, from :meth:`start`
    to :meth:`stop`, which returns the CPU time of each run (ms)."""

    def __init__(self) -> None:
        self._child: subprocess.Popen | None = None

    def start(self) -> None:
        self._child = subprocess.Popen(
            [sys.executable, __file__], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        atexit.register(self._kill)  # a run that fails leaves no yardstick behind

    def _kill(self) -> None:
        if self._child is not None and self._child.poll() is None:
            self._child.kill()
            self._child.wait(timeout=60)

    def stop(self) -> list[float]:
        if self._child is None:
            return []
        self._child.send_signal(signal.SIGTERM)
        out, err = self._child.communicate(timeout=60)
        if self._child.returncode != 0:
            raise SystemExit(f"the yardstick failed: {err.strip()}")
        return json.loads(out)["cpu_ms"]


def run(seconds: float) -> list[float]:
    """:func:`work` every :data:`PERIOD_S` for ``seconds`` (or until SIGTERM); the CPU time of each
    run, ms."""
    stopped = []
    signal.signal(signal.SIGTERM, lambda *_: stopped.append(True))
    cpu_ms = []
    end = time.monotonic() + seconds
    while not stopped and time.monotonic() < end:
        start = time.thread_time()
        work()
        cpu_ms.append((time.thread_time() - start) * 1e3)
        time.sleep(PERIOD_S)
    return cpu_ms


if __name__ == "__main__":
    if hasattr(os, "SCHED_IDLE"):  # a core no one else wants: the yardstick slows nothing it measures
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    times = run(float(sys.argv[1]) if len(sys.argv) > 1 else float("inf"))
    if len(sys.argv) > 1:
        print(f"the machine's yardstick: {spread(times)}")
    else:
        print(json.dumps({"cpu_ms": times}))
