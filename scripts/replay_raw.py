"""Replay a captured raw serial stream on a pseudo-terminal, paced like the device sent it.

    .venv/bin/python scripts/replay_raw.py FILE [--bytes-per-s B] [--loop]

Prints the pty's path as the first line (for ``vgyro record --port`` or the GUI), then writes FILE
at B bytes/s (default 6625: the MIMU4444 board's 106-byte packets at 62.5 Hz) until the end (or
forever with ``--loop``), and exits on SIGINT/SIGTERM. E.g. the sample board:
``scripts/replay_raw.py ../shared/realdata/mimu4444/exp_1_data.bin``.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
import tty


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--bytes-per-s", type=float, default=106 * 62.5)
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    args = parser.parse_args()
    data = open(args.file, "rb").read()
    master, slave = os.openpty()
    tty.setraw(slave)
    print(os.ttyname(slave), flush=True)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    chunk = max(1, int(args.bytes_per_s / 50))  # 50 writes a second
    start, sent = time.monotonic(), 0
    try:
        while True:
            for i in range(0, len(data), chunk):
                due = start + (sent + chunk) / args.bytes_per_s
                time.sleep(max(0.0, due - time.monotonic()))
                os.write(master, data[i : i + chunk])
                sent += len(data[i : i + chunk])
            if not args.loop:
                return 0
    except KeyboardInterrupt:
        return 0
    finally:
        os.close(master)
        os.close(slave)


if __name__ == "__main__":
    sys.exit(main())
