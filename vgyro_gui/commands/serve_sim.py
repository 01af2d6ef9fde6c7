"""``vgyro serve-sim``: serve a simulated gyro array on a pseudo-terminal until SIGTERM or SIGINT.

``--format ascii|binary`` (with its options) or ``--frame-spec FILE`` (any frame description: the
simulated array then has that many gyros and sends its other channels too). The first line on
stdout is the port's path (flushed at once), for ``vgyro record --port`` or the
GUI. At the end, one summary line of what was sent goes to stderr.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from types import FrameType

from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.commands.wire_options import add_format_options, format_from_args, nominal_rate
from vgyro_gui.errors import DataError

#: the frame rates served, Hz: above 1e5 frames/s a pseudo-terminal and the Python writer fall
#: behind, so the frames would only pile up in memory
RATE_RANGE_HZ = (1e-3, 1e5)


#: ``vgyro serve-sim --help``, written for a terminal
SERVE_SIM_HELP = """\
Serve a simulated gyro array on a pseudo-terminal until Ctrl+C or SIGTERM.

  vgyro serve-sim --format ascii
  vgyro record --port /dev/pts/5 --seconds 60 -o test.csv   (in another shell)

The first line on stdout is the port's path, to open like a real serial port
(vgyro record --port, or the Acquisition tab). --frame-spec FILE serves any
frame description (that many gyros, and its other channels). --garbage,
--corrupt and --drop inject faults. At the end one summary line of what was
sent goes to stderr.
"""


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(
        name,
        help="serve a simulated gyro array on a pseudo-terminal",
        description=SERVE_SIM_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_format_options(p)
    p.add_argument(
        "--rate", type=float, metavar="HZ", help="frames per second (default: the description's, else 100)"
    )
    p.add_argument("--garbage", type=float, default=0.0, metavar="F", help="fraction of junk bytes, [0, 1)")
    p.add_argument("--corrupt", type=float, default=0.0, metavar="F", help="fraction of corrupted frames")
    p.add_argument("--drop", type=float, default=0.0, metavar="F", help="fraction of frames left out")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="random seed (noise and faults)")
    p.add_argument("--checksum", action="store_true", help="ASCII lines end in an NMEA-style *hh checksum")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    fmt = format_from_args(args, checksum=args.checksum)
    rate_hz = nominal_rate(args.rate, fmt)
    low, high = RATE_RANGE_HZ
    if not low <= rate_hz <= high:
        raise DataError(f"--rate {rate_hz:g}: expected {low:g} to {high:g} frames per second")
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    device = SimulatedDevice(
        fmt,
        rate_hz=rate_hz,
        garbage=args.garbage,
        corrupt=args.corrupt,
        drop=args.drop,
        seed=args.seed,
    )
    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        device.start()
        sys.stdout.write(device.port + "\n")
        sys.stdout.flush()
        stop.wait()
    finally:
        device.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    c = device.counters()
    sys.stderr.write(
        f"serve-sim: {c.frames_sent} frames sent ({c.corrupted} corrupted), {c.dropped} dropped, "
        f"{c.overflowed} overflowed, {c.garbage_bytes} junk bytes\n"
    )
    return 0
