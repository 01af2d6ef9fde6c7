"""``vgyro record``: record a serial gyro array to a crash-safe CSV, headless (overnight runs).

``vgyro record --port PATH [--format ascii|binary [format options] | --frame-spec FILE] [--baud B]
[--rate HZ] --seconds S -o FILE [--force] [--json]``. With ``--frame-spec`` the CSV has the
description's gyro columns, then its other channels (acc*, temp*, mag*), and ``t`` comes from the
device timestamp when the description has one.

``--seconds`` is host time from the first frame received: the recording holds the frames whose ``t``
is below S (``t`` follows host time wherever the device's counter or clock disagrees with it, see
docs/wire_formats.md) and that arrived within S (plus the link's latency tolerance) of host time.
Progress goes to stderr every few seconds. With
``--json``, stdout gets one object at the end: ``frames`` (rows written), ``dropped`` (sequence
numbers between the first and last row that never arrived intact), ``parse_errors``,
``checksum_errors``, ``reconnects`` and ``seconds`` (time covered: the last ``t`` plus one period).
SIGINT and SIGTERM stop the recording cleanly, keeping everything received.

Exit status: 0 when the file holds the ``--seconds`` asked for (its sidecar says ``complete: true``);
:data:`EXIT_INCOMPLETE` (3) when the recording stopped before (a signal, or the device fell silent for
longer than :data:`OVERRUN_S`): the file is valid up to there and the sidecar says ``complete: false``
with a ``note``; 2 for an error (a port that does not open, no frame received, a full disk: the
message names the file and the counters, and every row written stays). A restart of the device's
counter, a silence or a reconnection is a gap in ``t`` placed by host time and listed in the
sidecar's ``gaps`` (never spliced). A frame rate measured more than :data:`RATE_TOLERANCE` away
from ``--rate`` gives a warning: ``t`` is computed from ``--rate``.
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

import numpy as np

from vgyro_gui.acquisition.live_session import LiveSession, SourceChoice, make_recorder
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.recorder import Recorder, sidecar_path
from vgyro_gui.acquisition.ring_buffer import FrameBlock
from vgyro_gui.acquisition.serial_source import SerialSource
from vgyro_gui.acquisition.time_base import LATENCY_TOLERANCE_S
from vgyro_gui.commands.wire_options import (
    add_format_options,
    describe_link,
    format_from_args,
    format_options_of,
    nominal_rate,
)
from vgyro_gui.errors import DataError, DeviceError
from vgyro_gui.io.outputs import check_output
from vgyro_gui.io.readers import check_rate_hz

#: seconds between progress lines on stderr
PROGRESS_INTERVAL_S = 5.0
#: once the first frame is in, stop anyway this long after ``--seconds`` if frames stopped coming
OVERRUN_S = 5.0
#: the exit status of a recording that stopped before ``--seconds``
EXIT_INCOMPLETE = 3
#: the longest recording asked for, s (a year: beyond it ``--seconds`` is a typing mistake)
MAX_SECONDS = 366 * 86400.0
#: a measured frame rate further than this (relative) from ``--rate`` earns a warning
RATE_TOLERANCE = 0.1
#: ``vgyro record --help``: the docstring above, written for a terminal
RECORD_HELP = f"""\
Record a serial gyro array to a crash-safe CSV file, headless (overnight runs).

  vgyro record --port /dev/ttyUSB0 --seconds 7200 -o overnight.csv --json

--seconds is host time from the first frame received (a glitch of the device's
counter or clock does not shorten it). Progress goes to stderr every few
seconds; Ctrl+C (SIGINT) or SIGTERM stops the recording cleanly, keeping
everything received. With --frame-spec the CSV has the description's gyro
columns, then its other channels (acc*, temp*, mag*).

With --json, stdout gets one JSON object at the end: frames (rows written),
dropped (sequence numbers that never arrived intact), parse_errors,
checksum_errors, reconnects and seconds (time covered).

A restart of the device's counter, a silence or a reconnection is a gap in t,
never spliced, listed in the JSON sidecar beside the file (overnight.csv.json).
A frame rate more than {RATE_TOLERANCE:.0%} away from --rate gives a warning (t is
computed from --rate).

exit status:
  0  the file holds the --seconds asked for (sidecar: complete: true)
  {EXIT_INCOMPLETE}  stopped early (a signal, or the device silent for over {OVERRUN_S:g} s): the
     file is valid up to there (sidecar: complete: false, with a note)
  2  an error (the port does not open, no frame, a full disk): the message
     names the file and the counters; every row written stays
"""
#: frames the live session's ring buffer holds (record writes every block; nothing reads the ring)
RING_FRAMES = 1024


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    """Register ``vgyro record``."""
    p = sub.add_parser(
        name,
        help="record a serial gyro array to CSV (headless)",
        description=RECORD_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--port", required=True, help="serial port path (e.g. /dev/ttyACM0, or serve-sim's)")
    add_format_options(p)
    p.add_argument("--checksum", action="store_true", help="ASCII lines end in an NMEA-style *hh checksum")
    p.add_argument("--baud", type=int, default=PortSettings.baud, help="baud rate (default %(default)s)")
    p.add_argument("--rate", type=float, help="nominal frame rate, Hz (default: the description's, else 100)")
    p.add_argument("--seconds", type=float, required=True, help="duration from the first frame, s")
    p.add_argument("-o", "--output", required=True, help="CSV file to write (FILE.json beside it)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.add_argument("--wait", type=float, default=30.0, help="give up if no frame comes in this long, s")
    p.add_argument("--json", action="store_true", help="print the counters as JSON on stdout at the end")
    p.set_defaults(run=run)


class _Window:
    """The gate of the recording (see :meth:`LiveSession.start`): the frames of the ``seconds`` after
    the first frame.

    ``--seconds`` is host time. A frame is inside while its ``t`` (the reader's time base, which follows
    host time wherever the counter or the device clock disagrees with it) is below ``seconds`` and it
    arrived within ``seconds`` plus the link's latency tolerance of host time; the window is full at the
    first frame that is not.
    """

    def __init__(self, rate_hz: float, seconds: float) -> None:
        self.rate_hz = rate_hz
        self.seconds = seconds
        self.slots = max(1, math.ceil(seconds * rate_hz - 1e-9))  # frame periods in the window
        self.first: tuple[float, float] | None = None  # t, host_t of the first frame
        self.first_host_t: float | None = None
        self.full = threading.Event()

    def __call__(self, block: FrameBlock) -> FrameBlock | None:
        if self.full.is_set() or len(block) == 0:
            return None
        t = block.t if block.t is not None else block.seq / self.rate_hz
        if self.first is None:
            self.first = (float(t[0]), float(block.host_t[0]))
            self.first_host_t = self.first[1]
        t0, host0 = self.first
        slot = np.rint((t - t0) * self.rate_hz)
        inside = (slot < self.slots) & (block.host_t - host0 < self.seconds + LATENCY_TOLERANCE_S)
        if not inside.all():
            self.full.set()
            block = block.select(np.cumprod(inside).astype(bool))
        elif slot[-1] >= self.slots - 1:
            self.full.set()  # the last slot is in
        return block


def _check_options(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.seconds) and 0 < args.seconds <= MAX_SECONDS):
        raise DataError(f"--seconds {args.seconds:g}: expected a duration above 0, up to {MAX_SECONDS:g} s")
    check_rate_hz(args.rate, f"--rate {args.rate:g}")
    if not (math.isfinite(args.wait) and args.wait > 0):
        raise DataError(f"--wait {args.wait:g}: expected a positive number of seconds")
    check_output(args.output, force=True, inputs=(args.frame_spec, args.port), option="-o")


def run(args: argparse.Namespace) -> int:
    """Record, then print the summary; returns the exit status (see the module's doc)."""
    fmt = format_from_args(args, checksum=args.checksum)  # the options checked, as the CLI words them
    args.rate = nominal_rate(args.rate, fmt)
    _check_options(args)
    choice = SourceChoice(
        args.port, PortSettings(baud=args.baud), "ascii-checksum" if args.checksum else args.format,
        args.rate, args.frame_spec, format_options_of(args),
    )  # fmt: skip
    session = LiveSession(choice, capacity=RING_FRAMES)  # the GUI's assembly of reader and recorder
    recorder = make_recorder(choice, args.output, args.force, args.port)
    window = _Window(args.rate, args.seconds)
    try:
        session.start(recorder, gate=window)
    except DeviceError:
        _discard(recorder)
        raise
    source = session.source
    assert source is not None
    sys.stderr.write(f"{args.port} open: recording {args.seconds:g} s to {args.output}\n")
    sys.stderr.flush()
    try:
        stopped_by = _wait(args, source, recorder, window)
    except DeviceError:
        session.stop()
        _discard(recorder)
        raise
    session.stop()
    stats = source.stats
    session.update_recorder_counters()
    complete = window.full.is_set() and not stopped_by
    note = None
    if not complete:
        why = stopped_by or f"no frame for {OVERRUN_S:g} s past the end (the device stopped sending)"
        note = f"{why}: stopped after {_seconds(args, recorder):.2f} s of the {args.seconds:g} s asked for"
    try:
        recorder.close(complete=complete, note=note)
    except DataError:
        sys.stderr.write(_summary(args, recorder, stats)[1] + "\n")  # the counters of what was written
        raise
    summary, line = _summary(args, recorder, stats)  # after close: every frame drained
    if note is not None:
        sys.stderr.write(f"{note}; {args.output} is complete to there (sidecar: complete: false)\n")
    if len(stats.gaps):
        sys.stderr.write(
            f"{len(stats.gaps)} gap(s) in t (" + ", ".join(sorted({g.reason for g in stats.gaps})) + "): "
            f"listed in {sidecar_path(recorder.path).name}\n"
        )
    _warn_about_rate(args, recorder)
    _note_time_base(args, recorder, stats)
    sys.stderr.write(line + "\n")
    if args.json:
        sys.stdout.write(json.dumps(summary) + "\n")
        sys.stdout.flush()
    return 0 if complete else EXIT_INCOMPLETE


def _seconds(args: argparse.Namespace, recorder: Recorder) -> float:
    """The duration recorded so far, s (the last t plus one frame period)."""
    return recorder.seconds + 1.0 / args.rate if recorder.frames else 0.0


def _summary(args: argparse.Namespace, recorder: Recorder, stats) -> tuple[dict, str]:
    """The ``--json`` summary and the closing line of stderr, from the recorder's counters."""
    seconds = _seconds(args, recorder)
    summary = {
        "frames": recorder.frames,
        "dropped": recorder.dropped,
        "parse_errors": stats.parse_errors,
        "checksum_errors": stats.checksum_errors,
        "reconnects": stats.reconnects,
        "seconds": round(seconds, 6),
    }
    line = (
        f"recorded {summary['frames']} frames ({seconds:.2f} s) to {args.output}: "
        f"{summary['dropped']} dropped, {stats.parse_errors} parse errors, "
        f"{stats.checksum_errors} checksum errors, {stats.reconnects} reconnects"
    )
    return summary, line


def _discard(recorder: Recorder) -> None:
    """Close ``recorder`` and remove its header-only file and sidecar (nothing was recorded)."""
    recorder.close(complete=False)
    recorder.path.unlink(missing_ok=True)
    sidecar_path(recorder.path).unlink(missing_ok=True)


def _note_time_base(args: argparse.Namespace, recorder: Recorder, stats) -> None:
    """Say what the time base did where the device's counter or clock disagreed with host time."""
    said = []
    if stats.glitches:
        said.append(
            f"{stats.glitches} frame(s) whose counter ran ahead of host time were placed by host time"
        )
    if stats.intruders:
        said.append(f"{stats.intruders} line(s) that parsed but were not the device's frames were dropped")
    if stats.device_time_rejected:
        share = stats.device_time_rejected / max(1, recorder.frames)
        why = (
            "a device clock coarser than the frames"
            if share > 0.5
            else "the device clock stepped back or ahead"
        )
        said.append(
            f"{stats.device_time_rejected} device time stamp(s) not used ({why}): those frames are timed by "
            "their counter"
        )
    for line in said:
        sys.stderr.write(f"note: {args.port}: {line} (counted in the sidecar)\n")


def _warn_about_rate(args: argparse.Namespace, recorder: Recorder) -> None:
    """Warn when the frames came at a rate far from ``--rate`` (``t`` assumes ``--rate``; not said when
    t comes from the device's own clock)."""
    measured = recorder.measured_rate_hz
    if recorder.time_source == "device" or measured is None:
        return
    if abs(measured / args.rate - 1.0) > RATE_TOLERANCE:
        sys.stderr.write(
            f"warning: {args.port}: frames came at {measured:.4g} Hz by the host clock, not the "
            f"{args.rate:g} Hz of --rate; t is wrong by that factor "
            f"(record again with --rate {measured:.4g})\n"
        )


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
                    f"or blocks; {describe_link(source.diagnosis())}); "
                    f"nothing recorded, {args.output} removed"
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
