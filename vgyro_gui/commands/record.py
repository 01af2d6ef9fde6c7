"""``vgyro record``: record a serial gyro array to a crash-safe CSV, headless (overnight runs).

``vgyro record --port PATH [--format ascii|binary [format options] | --frame-spec FILE] [--baud B]
[--rate HZ] --seconds S -o FILE [--force] [--json]``. With ``--frame-spec`` the CSV has the
description's gyro columns, then its other channels (acc*, temp*, mag*), and ``t`` comes from the
device timestamp when the description has one.

``--seconds`` counts from the first frame received; the recording holds the frames whose sequence
time ``t`` is below S. Progress goes to stderr every few seconds. With
``--json``, stdout gets one object at the end: ``frames`` (rows written), ``dropped`` (sequence
numbers between the first and last row that never arrived intact), ``parse_errors``,
``checksum_errors``, ``reconnects`` and ``seconds`` (time covered: the last ``t`` plus one period).
SIGINT and SIGTERM stop the recording cleanly, keeping everything received.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
import time
from types import FrameType

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.ring_buffer import FrameBlock, RingBuffer
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.commands.wire_options import (
    add_format_options,
    describe_link,
    format_from_args,
    nominal_rate,
    recorder_channels,
)
from vgyro_gui.errors import DataError, DeviceError

#: seconds between progress lines on stderr
PROGRESS_INTERVAL_S = 5.0
#: once the first frame is in, stop anyway this long after ``--seconds`` if frames stopped coming
OVERRUN_S = 5.0


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    """Register ``vgyro record``."""
    p = sub.add_parser(name, help="record a serial gyro array to CSV (headless)", description=__doc__)
    p.add_argument("--port", required=True, help="serial port path (e.g. /dev/ttyACM0, or serve-sim's)")
    add_format_options(p)
    p.add_argument("--baud", type=int, default=PortSettings.baud, help="baud rate (default %(default)s)")
    p.add_argument("--rate", type=float, help="nominal frame rate, Hz (default: the description's, else 100)")
    p.add_argument("--seconds", type=float, required=True, help="duration from the first frame, s")
    p.add_argument("-o", "--output", required=True, help="CSV file to write (FILE.json beside it)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.add_argument("--wait", type=float, default=30.0, help="give up if no frame comes in this long, s")
    p.add_argument("--json", action="store_true", help="print the counters as JSON on stdout at the end")
    p.set_defaults(run=run)


class _Window:
    """Forwards frames to the recorder until the one due ``seconds`` after the first frame.

    The window holds ``ceil(seconds * rate_hz)`` sequence numbers from the first one received; it is
    full when its last one (or any later one) has come.
    """

    def __init__(self, recorder: Recorder, rate_hz: float, seconds: float) -> None:
        self.recorder = recorder
        self.slots = max(1, math.ceil(seconds * rate_hz - 1e-9))
        self.first_index: int | None = None
        self.first_host_t: float | None = None
        self.full = threading.Event()

    def __call__(self, block: FrameBlock) -> None:
        if self.full.is_set() or len(block) == 0:
            return
        if self.first_index is None:
            self.first_index, self.first_host_t = int(block.seq[0]), float(block.host_t[0])
        inside = (block.seq - self.first_index) < self.slots
        if not inside.all():
            block = FrameBlock(
                block.host_t[inside],
                block.seq[inside],
                block.rates[inside],
                None if block.device_t is None else block.device_t[inside],
                block.gap_before,
            )
        self.recorder.submit(block)
        if not inside.all() or (len(block) and block.seq[-1] - self.first_index >= self.slots - 1):
            self.full.set()


def run(args: argparse.Namespace) -> int:
    """Record, then print the summary; returns the exit status."""
    if not args.seconds > 0:
        raise DataError(f"--seconds must be positive, got {args.seconds}")
    settings = PortSettings(baud=args.baud)
    fmt = format_from_args(args)
    args.rate = nominal_rate(args.rate, fmt)
    recorder = Recorder(
        args.output, fmt.n_gyros, args.rate, fmt.name, settings, force=args.force, port=args.port,
        **recorder_channels(fmt),
    )  # fmt: skip
    window = _Window(recorder, args.rate, args.seconds)
    source = SerialSource(
        args.port, settings, fmt, ring=RingBuffer(capacity=1024, n_channels=fmt.n_gyros),
        on_frames=window, rate_hz=args.rate,
    )  # fmt: skip
    try:
        source.start()
    except DeviceError:
        recorder.close()
        recorder.path.unlink()
        sidecar_path(recorder.path).unlink()
        raise
    sys.stderr.write(f"{args.port} open: recording {args.seconds:g} s to {args.output}\n")
    sys.stderr.flush()
    stopped_by = _wait(args, source, recorder, window)
    source.stop()
    stats = source.stats
    recorder.update_counters(
        parse_errors=stats.parse_errors, checksum_errors=stats.checksum_errors, reconnects=stats.reconnects
    )
    recorder.close()
    seconds = recorder.seconds + 1.0 / args.rate if recorder.frames else 0.0
    if stopped_by:
        sys.stderr.write(f"{stopped_by}: stopped after {seconds:.2f} s; {args.output} is complete to there\n")
    summary = {
        "frames": recorder.frames,
        "dropped": recorder.dropped,
        "parse_errors": stats.parse_errors,
        "checksum_errors": stats.checksum_errors,
        "reconnects": stats.reconnects,
        "seconds": round(seconds, 6),
    }
    sys.stderr.write(
        f"recorded {summary['frames']} frames ({seconds:.2f} s) to {args.output}: "
        f"{summary['dropped']} dropped, {stats.parse_errors} parse errors, "
        f"{stats.checksum_errors} checksum errors, {stats.reconnects} reconnects\n"
    )
    if args.json:
        sys.stdout.write(json.dumps(summary) + "\n")
        sys.stdout.flush()
    return 0


def _wait(args: argparse.Namespace, source: SerialSource, recorder: Recorder, window: _Window) -> str:
    """Wait until the window is full, a signal comes or the device falls silent; returns the signal."""
    signalled: list[str] = []

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        signalled.append(signal.Signals(signum).name)
        window.full.set()

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        started = time.monotonic()
        next_progress = started + PROGRESS_INTERVAL_S
        while not window.full.wait(0.2):
            now = time.monotonic()
            if recorder.error is not None:
                break  # close() raises it
            if window.first_host_t is None and now - started > args.wait:
                raise DeviceError(
                    f"{args.port}: no {source.fmt.name} frame received in {args.wait:g} s "
                    f"(check --format/--frame-spec and --baud; {source.stats.parse_errors} unreadable lines "
                    f"or blocks; {describe_link(source.diagnosis())})"
                )
            if window.first_host_t is not None and now - window.first_host_t > args.seconds + OVERRUN_S:
                break  # the device stopped sending before the end
            if now >= next_progress:
                _progress(args, source, recorder, window, now)
                next_progress = now + PROGRESS_INTERVAL_S
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return signalled[0] if signalled else ""


def _progress(
    args: argparse.Namespace, source: SerialSource, recorder: Recorder, window: _Window, now: float
) -> None:
    stats = source.stats
    if window.first_host_t is None:
        sys.stderr.write(f"waiting for the first frame on {args.port} ({stats.state})\n")
        return
    sys.stderr.write(
        f"{now - window.first_host_t:7.1f} s of {args.seconds:g} s: {recorder.frames} frames, "
        f"{recorder.dropped} dropped, {stats.parse_errors + stats.checksum_errors} bad, "
        f"{stats.rate_hz:.1f} Hz, {stats.state}\n"
    )
